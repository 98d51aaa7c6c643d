#include "shared/io/line_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "shared/io/file_util.h"
#include "shared/io/image_codec.h"

namespace cartomatic::io {
namespace {

// Tableau-like palette, RGB.
constexpr std::array<std::array<uint8_t, 3>, 8> kPalette = {{{31, 119, 180},
                                                             {255, 127, 14},
                                                             {44, 160, 44},
                                                             {214, 39, 40},
                                                             {148, 103, 189},
                                                             {140, 86, 75},
                                                             {227, 119, 194},
                                                             {127, 127, 127}}};
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTickScale = 0.45;
constexpr double kLabelScale = 0.55;
const cv::Scalar kBlack(0, 0, 0);
const cv::Scalar kGrid(225, 225, 225);

cv::Scalar Bgr(const std::array<uint8_t, 3>& rgb) { return cv::Scalar(rgb[2], rgb[1], rgb[0]); }

std::string TickLabel(double v) {
  char buf[32];
  if (v != 0.0 && (std::abs(v) >= 1e5 || std::abs(v) < 1e-3)) {
    std::snprintf(buf, sizeof(buf), "%.0e", v);
  } else {
    std::snprintf(buf, sizeof(buf), "%.4g", v);
  }
  return buf;
}

cv::Size TextSize(const std::string& s, double scale) {
  int baseline = 0;
  return cv::getTextSize(s, kFont, scale, 1, &baseline);
}

void Text(cv::Mat& img, const std::string& s, cv::Point at, double scale, bool bold = false) {
  cv::putText(img, s, at, kFont, scale, kBlack, bold ? 2 : 1, cv::LINE_AA);
}

void DashedLine(cv::Mat& img, cv::Point2d a, cv::Point2d b, const cv::Scalar& color, int width) {
  const double len = cv::norm(b - a);
  constexpr double kDash = 8.0, kGap = 5.0;
  for (double t = 0.0; t < len; t += kDash + kGap) {
    const double e = std::min(len, t + kDash);
    cv::line(img, a + (b - a) * (t / len), a + (b - a) * (e / len), color, width, cv::LINE_AA);
  }
}

}  // namespace

std::vector<double> NiceTicks(double lo, double hi, int target) {
  if (!(hi > lo) || target < 1) return {lo};
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10.0 * mag;
  for (double m : {1.0, 2.0, 5.0}) {
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  }
  std::vector<double> ticks;
  // Integer multiples, so 0.1 * 3 is not accumulated as 0.30000000000000004.
  const int64_t first = static_cast<int64_t>(std::floor(lo / step + 1e-9));
  const int64_t last = static_cast<int64_t>(std::ceil(hi / step - 1e-9));
  for (int64_t k = first; k <= last; ++k) ticks.push_back(static_cast<double>(k) * step);
  return ticks;
}

Result<std::vector<uint8_t>> RenderLinePlotPng(std::span<const PlotSeries> series,
                                               const LinePlotOptions& options) {
  if (options.width < 200 || options.height < 150) {
    return InvalidArgumentError("plot size " + std::to_string(options.width) + " x " +
                                std::to_string(options.height) + " is below 200 x 150");
  }
  // Data range.
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double x_lo = kInf, x_hi = -kInf, y_lo = kInf, y_hi = -kInf;
  for (size_t s = 0; s < series.size(); ++s) {
    const PlotSeries& p = series[s];
    if (p.x.size() != p.y.size() || (!p.error.empty() && p.error.size() != p.y.size())) {
      return InvalidArgumentError("series " + std::to_string(s) + " ('" + p.label +
                                  "'): x, y and error sizes differ");
    }
    for (size_t k = 0; k < p.x.size(); ++k) {
      if (!std::isfinite(p.x[k]) || !std::isfinite(p.y[k])) continue;
      if (options.log2_x && p.x[k] <= 0) {
        return InvalidArgumentError("series '" + p.label + "': x <= 0 on a logarithmic axis");
      }
      const double e = p.error.empty() || !std::isfinite(p.error[k]) ? 0.0 : std::abs(p.error[k]);
      x_lo = std::min(x_lo, p.x[k]);
      x_hi = std::max(x_hi, p.x[k]);
      y_lo = std::min(y_lo, p.y[k] - e);
      y_hi = std::max(y_hi, p.y[k] + e);
    }
  }
  if (!std::isfinite(x_lo)) return InvalidArgumentError("nothing to plot: no finite point");
  for (double t : options.x_ticks) {
    x_lo = std::min(x_lo, t);
    x_hi = std::max(x_hi, t);
  }
  x_lo = options.x_min.value_or(x_lo);
  x_hi = options.x_max.value_or(x_hi);
  if (!options.y_min && options.y_from_zero && y_lo > 0) y_lo = 0.0;
  y_lo = options.y_min.value_or(y_lo);
  y_hi = options.y_max.value_or(y_hi);
  auto fx = [&](double x) { return options.log2_x ? std::log2(x) : x; };
  double ax_lo = fx(x_lo), ax_hi = fx(x_hi);
  if (!(ax_hi > ax_lo)) {
    ax_lo -= 0.5;
    ax_hi += 0.5;
  }
  if (!(y_hi > y_lo)) {
    y_hi = y_lo + 1.0;
  }
  const std::vector<double> y_ticks = NiceTicks(y_lo, y_hi, 6);
  if (!options.y_min) y_lo = std::min(y_lo, y_ticks.front());
  if (!options.y_max) y_hi = std::max(y_hi, y_ticks.back());
  std::vector<double> x_ticks = options.x_ticks;
  if (x_ticks.empty()) {
    if (options.log2_x) {
      for (double e = std::ceil(ax_lo); e <= ax_hi + 1e-9; ++e) x_ticks.push_back(std::exp2(e));
    } else {
      x_ticks = NiceTicks(x_lo, x_hi, 8);
    }
  }
  // A little air on both sides of the x range.
  const double pad = 0.03 * (ax_hi - ax_lo);
  ax_lo -= pad;
  ax_hi += pad;

  // Layout.
  int y_label_width = 0;
  for (double t : y_ticks)
    y_label_width = std::max(y_label_width, TextSize(TickLabel(t), kTickScale).width);
  const int left = 30 + y_label_width + (options.y_label.empty() ? 0 : 22);
  const int right = options.width - 20;
  const int top = options.title.empty() ? 20 : 45;
  const int bottom = options.height - (options.x_label.empty() ? 35 : 60);
  if (right - left < 50 || bottom - top < 50) {
    return InvalidArgumentError("plot too small for its labels");
  }
  auto px = [&](double x) { return left + (fx(x) - ax_lo) / (ax_hi - ax_lo) * (right - left); };
  auto py = [&](double y) { return bottom - (y - y_lo) / (y_hi - y_lo) * (bottom - top); };

  cv::Mat img(options.height, options.width, CV_8UC3, cv::Scalar(255, 255, 255));
  // Grid and ticks.
  for (double t : y_ticks) {
    if (t < y_lo - 1e-9 || t > y_hi + 1e-9) continue;
    const int y = static_cast<int>(std::lround(py(t)));
    cv::line(img, {left, y}, {right, y}, kGrid, 1);
    cv::line(img, {left - 5, y}, {left, y}, kBlack, 1);
    const std::string s = TickLabel(t);
    const cv::Size sz = TextSize(s, kTickScale);
    Text(img, s, {left - 8 - sz.width, y + sz.height / 2}, kTickScale);
  }
  for (double t : x_ticks) {
    if (fx(t) < ax_lo || fx(t) > ax_hi) continue;
    const int x = static_cast<int>(std::lround(px(t)));
    cv::line(img, {x, top}, {x, bottom}, kGrid, 1);
    cv::line(img, {x, bottom}, {x, bottom + 5}, kBlack, 1);
    const std::string s = TickLabel(t);
    const cv::Size sz = TextSize(s, kTickScale);
    Text(img, s, {x - sz.width / 2, bottom + 10 + sz.height}, kTickScale);
  }
  cv::rectangle(img, cv::Point(left, top), cv::Point(right, bottom), kBlack, 1);

  // Labels.
  if (!options.title.empty()) {
    const cv::Size sz = TextSize(options.title, 0.65);
    Text(img, options.title, {(options.width - sz.width) / 2, 28}, 0.65, true);
  }
  if (!options.x_label.empty()) {
    const cv::Size sz = TextSize(options.x_label, kLabelScale);
    Text(img, options.x_label, {(left + right - sz.width) / 2, options.height - 15}, kLabelScale);
  }
  if (!options.y_label.empty()) {
    const cv::Size sz = TextSize(options.y_label, kLabelScale);
    cv::Mat label(sz.height + 8, sz.width + 4, CV_8UC3, cv::Scalar(255, 255, 255));
    Text(label, options.y_label, {2, sz.height + 2}, kLabelScale);
    cv::rotate(label, label, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int y0 = std::max(0, (top + bottom - label.rows) / 2);
    if (y0 + label.rows <= img.rows && 6 + label.cols <= img.cols) {
      label.copyTo(img(cv::Rect(6, y0, label.cols, label.rows)));
    }
  }

  // Series, clipped to the plot area.
  cv::Mat area = img(cv::Rect(left + 1, top + 1, right - left - 1, bottom - top - 1));
  const cv::Point2d shift(-(left + 1), -(top + 1));
  for (size_t s = 0; s < series.size(); ++s) {
    const PlotSeries& p = series[s];
    const cv::Scalar color = Bgr(p.color.value_or(kPalette[s % kPalette.size()]));
    std::optional<cv::Point2d> previous;
    for (size_t k = 0; k < p.x.size(); ++k) {
      if (!std::isfinite(p.x[k]) || !std::isfinite(p.y[k])) {
        previous.reset();
        continue;
      }
      const cv::Point2d q(px(p.x[k]), py(p.y[k]));
      if (previous) {
        if (p.dashed) {
          DashedLine(area, *previous + shift, q + shift, color, 2);
        } else {
          cv::line(area, *previous + shift, q + shift, color, 2, cv::LINE_AA);
        }
      }
      if (!p.error.empty() && std::isfinite(p.error[k]) && p.error[k] != 0.0) {
        const double e = std::abs(p.error[k]);
        const cv::Point2d lo(q.x, py(p.y[k] - e)), hi(q.x, py(p.y[k] + e));
        cv::line(area, lo + shift, hi + shift, color, 1, cv::LINE_AA);
        cv::line(area, lo + shift + cv::Point2d(-4, 0), lo + shift + cv::Point2d(4, 0), color, 1,
                 cv::LINE_AA);
        cv::line(area, hi + shift + cv::Point2d(-4, 0), hi + shift + cv::Point2d(4, 0), color, 1,
                 cv::LINE_AA);
      }
      if (p.markers) cv::circle(area, q + shift, 4, color, cv::FILLED, cv::LINE_AA);
      previous = q;
    }
  }

  // Legend, top right inside the axes.
  int legend_width = 0, entries = 0;
  for (const PlotSeries& p : series) {
    if (p.label.empty()) continue;
    legend_width = std::max(legend_width, TextSize(p.label, kTickScale).width);
    ++entries;
  }
  if (entries > 0) {
    constexpr int kRow = 20;
    const int w = legend_width + 50, h = entries * kRow + 8;
    const cv::Point corner(right - w - 8, top + 8);
    cv::rectangle(img, corner, corner + cv::Point(w, h), cv::Scalar(255, 255, 255), cv::FILLED);
    cv::rectangle(img, corner, corner + cv::Point(w, h), cv::Scalar(160, 160, 160), 1);
    int row = 0;
    for (size_t s = 0; s < series.size(); ++s) {
      const PlotSeries& p = series[s];
      if (p.label.empty()) continue;
      const cv::Scalar color = Bgr(p.color.value_or(kPalette[s % kPalette.size()]));
      const int y = corner.y + 14 + row * kRow;
      const cv::Point2d a(corner.x + 8, y - 4), b(corner.x + 36, y - 4);
      if (p.dashed) {
        DashedLine(img, a, b, color, 2);
      } else {
        cv::line(img, a, b, color, 2, cv::LINE_AA);
      }
      if (p.markers) cv::circle(img, (a + b) * 0.5, 4, color, cv::FILLED, cv::LINE_AA);
      Text(img, p.label, {corner.x + 42, y}, kTickScale);
      ++row;
    }
  }

  CARTO_CHECK(img.type() == CV_8UC3);
  Result<std::string> png =
      EncodePng8(img.cols, img.rows, 3, img.data, img.step[0], PixelOrder::kBgr);
  if (!png.ok()) return png.status().WithContext("the plot");
  return std::vector<uint8_t>(png->begin(), png->end());
}

Status WriteLinePlotPng(const std::string& path, std::span<const PlotSeries> series,
                        const LinePlotOptions& options) {
  Result<std::vector<uint8_t>> png = RenderLinePlotPng(series, options);
  if (!png.ok()) return png.status().WithContext(path);
  return WriteFileAtomically(
      path, std::string_view(reinterpret_cast<const char*>(png->data()), png->size()));
}

}  // namespace cartomatic::io
