// Line plots as PNG (OpenCV drawing, no plotting library): axes, ticks,
// labels, a legend, series with optional error bars. Used for the exploration
// benchmark's Fig. 6 (time against robot count) and coverage-over-time curves.
#ifndef CARTOMATIC_SHARED_IO_LINE_PLOT_H_
#define CARTOMATIC_SHARED_IO_LINE_PLOT_H_

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "shared/core/status.h"

namespace cartomatic::io {

struct PlotSeries {
  std::string label;          // Legend entry; empty = not in the legend.
  std::vector<double> x;      // Same size as y; need not be sorted (drawn in order).
  std::vector<double> y;      // Non-finite values break the line there.
  std::vector<double> error;  // Optional +-error bar per point (same size as y), or empty.
  std::optional<std::array<uint8_t, 3>> color;  // RGB; nullopt = palette colour by index.
  bool markers = true;                          // A dot at every point.
  bool dashed = false;  // Dashed line (e.g. a second metric of the same series).
};

struct LinePlotOptions {
  int width = 800;   // Pixels.
  int height = 500;  // Pixels.
  std::string title;
  std::string x_label;
  std::string y_label;
  bool log2_x = false;          // Logarithmic x axis (robot counts 1, 2, 4, 8 ...); x > 0.
  std::vector<double> x_ticks;  // Explicit x ticks (e.g. the robot counts); empty = automatic.
  std::optional<double> x_min, x_max;  // Axis range; nullopt = from the data.
  std::optional<double> y_min, y_max;
  bool y_from_zero = true;  // With y_min unset, start the y axis at 0 when the data allow.
};

// About `target` round tick values (1, 2 or 5 x 10^k apart), from the last at
// or below lo to the first at or above hi.
std::vector<double> NiceTicks(double lo, double hi, int target = 6);

// The plot as PNG bytes. kInvalidArgument for no finite point, series whose x,
// y and error sizes differ, x <= 0 on a log axis, or a size below 200 x 150.
Result<std::vector<uint8_t>> RenderLinePlotPng(std::span<const PlotSeries> series,
                                               const LinePlotOptions& options = {});

// Renders and writes atomically (file_util.h).
Status WriteLinePlotPng(const std::string& path, std::span<const PlotSeries> series,
                        const LinePlotOptions& options = {});

}  // namespace cartomatic::io

#endif  // CARTOMATIC_SHARED_IO_LINE_PLOT_H_
