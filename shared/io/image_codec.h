// Image files without OpenCV's codec stack (issue 17 §2): PNG through libpng
// (Debian's libpng16, the reference PNG library: http://www.libpng.org/pub/png/libpng.html)
// and binary Netpbm (P5 gray, P6 colour; netpbm.sourceforge.net/doc/pgm.html).
//
// Why: cv::imread / cv::imencode load libopencv_imgcodecs, which pulls in
// GDAL, HDF5 and ~140 libraries at process start; every `cartomatic` command
// paid ~0.2 s for them only to read a floor plan (docs/benchmarks.md).
//
// Decoded samples keep the file's values (no gamma or colour conversion):
// palettes are expanded to RGB (RGBA when the file has transparency), gray
// below 8 bits to 8 bits, and 16-bit samples stay 16-bit, as
// cv::IMREAD_UNCHANGED did. Colour channels are R, G, B, alpha last.
#ifndef CARTOMATIC_SHARED_IO_IMAGE_CODEC_H_
#define CARTOMATIC_SHARED_IO_IMAGE_CODEC_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "shared/core/status.h"

namespace cartomatic::io {

struct DecodedImage {
  int width = 0;
  int height = 0;
  int channels = 0;   // 1 gray, 2 gray + alpha, 3 RGB, 4 RGBA.
  int bit_depth = 8;  // 8 or 16: samples lie in [0, 2^bit_depth - 1].
  // Row 0 is the top row; width * channels samples per row.
  std::vector<uint16_t> samples;

  uint16_t max_value() const { return bit_depth == 16 ? 65535 : 255; }
  const uint16_t* row(int r) const {
    return samples.data() + static_cast<size_t>(r) * width * channels;
  }
};

struct DecodeLimits {
  int64_t max_pixels = int64_t{1} << 28;
  // Decoded bytes at the file's sample size (1 or 2 bytes per sample).
  int64_t max_decoded_bytes = int64_t{1} << 30;
};

// Decodes a PNG or binary PGM/PPM held in memory (told apart by their
// signatures). kDataLoss names what is wrong with a corrupt or unsupported
// file (`name` is used in the messages); kOutOfRange when it exceeds limits.
Result<DecodedImage> DecodeImage(std::string_view bytes, std::string_view name,
                                 const DecodeLimits& limits = {});

// True when `bytes` starts with the PNG signature.
bool IsPng(std::string_view bytes);

enum class PixelOrder { kRgb, kBgr };

// An 8-bit PNG file in memory: `channels` 1 (gray), 3 or 4 (colour in
// `order`, alpha last); row r starts at data + r * row_stride bytes, row 0 on
// top. kInvalidArgument for an empty image or a bad channel count or stride;
// kInternal if libpng fails.
Result<std::string> EncodePng8(int width, int height, int channels, const uint8_t* data,
                               size_t row_stride, PixelOrder order = PixelOrder::kRgb);

}  // namespace cartomatic::io

#endif  // CARTOMATIC_SHARED_IO_IMAGE_CODEC_H_
