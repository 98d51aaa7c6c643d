#include "shared/io/image_codec.h"

#include <png.h>

#include <cctype>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <optional>

namespace cartomatic::io {
namespace {

// ---------------------------------------------------------------------------
// libpng glue. libpng reports errors by longjmp to the setjmp of the calling
// function; the functions that call setjmp below allocate every C++ object
// they use before it, so the jump skips no destructor.

struct PngIo {
  const unsigned char* data = nullptr;
  size_t size = 0;
  size_t pos = 0;
  std::string* out = nullptr;  // Encoding.
  char error[200] = {};
};

void OnError(png_structp png, png_const_charp message) {
  auto* io = static_cast<PngIo*>(png_get_error_ptr(png));
  std::snprintf(io->error, sizeof(io->error), "%s", message);
  png_longjmp(png, 1);
}

void OnWarning(png_structp, png_const_charp) {}

void ReadBytes(png_structp png, png_bytep out, size_t n) {
  auto* io = static_cast<PngIo*>(png_get_io_ptr(png));
  if (n > io->size - io->pos) png_error(png, "file truncated");
  std::memcpy(out, io->data + io->pos, n);
  io->pos += n;
}

void WriteBytes(png_structp png, png_bytep in, size_t n) {
  auto* io = static_cast<PngIo*>(png_get_io_ptr(png));
  io->out->append(reinterpret_cast<const char*>(in), n);
}

void Flush(png_structp) {}

struct PngHeader {
  png_uint_32 width = 0;
  png_uint_32 height = 0;
  int channels = 0;
  int bit_depth = 0;
};

// Reads the header and sets the transformations; false on a libpng error.
bool ReadPngHeader(png_structp png, png_infop info, PngHeader* header) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_info(png, info);
  const int color = png_get_color_type(png, info);
  const int depth = png_get_bit_depth(png, info);
  if (color == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (color == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
  if (depth == 16) png_set_swap(png);  // Native (little-endian) 16-bit samples.
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  header->width = png_get_image_width(png, info);
  header->height = png_get_image_height(png, info);
  header->channels = png_get_channels(png, info);
  header->bit_depth = png_get_bit_depth(png, info);
  return true;
}

bool WritePngImage(png_structp png, png_infop info, int width, int height, int channels,
                   PixelOrder order, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  const int type = channels == 1   ? PNG_COLOR_TYPE_GRAY
                   : channels == 3 ? PNG_COLOR_TYPE_RGB
                                   : PNG_COLOR_TYPE_RGB_ALPHA;
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8,
               type, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 3);  // OpenCV's default for PNG.
  png_write_info(png, info);
  if (order == PixelOrder::kBgr && channels >= 3) png_set_bgr(png);
  png_write_image(png, rows);
  png_write_end(png, nullptr);
  return true;
}

bool ReadPngRows(png_structp png, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_image(png, rows);
  png_read_end(png, nullptr);
  return true;
}

Status CheckLimits(int64_t width, int64_t height, int64_t bytes_per_pixel,
                   const DecodeLimits& limits, std::string_view name) {
  if (width <= 0 || height <= 0) {
    return DataLossError(std::string(name) + ": image of " + std::to_string(width) + "x" +
                         std::to_string(height) + " pixels");
  }
  if (width > limits.max_pixels / height) {
    return OutOfRangeError(std::string(name) + ": image of " + std::to_string(width) + "x" +
                           std::to_string(height) + " pixels exceeds the limit of " +
                           std::to_string(limits.max_pixels) + " pixels");
  }
  if (width * height > limits.max_decoded_bytes / bytes_per_pixel) {
    return OutOfRangeError(std::string(name) + ": decoding " + std::to_string(width) + "x" +
                           std::to_string(height) + " pixels exceeds the limit of " +
                           std::to_string(limits.max_decoded_bytes) + " bytes");
  }
  return Status::Ok();
}

Result<DecodedImage> DecodePng(std::string_view bytes, std::string_view name,
                               const DecodeLimits& limits) {
  PngIo io;
  io.data = reinterpret_cast<const unsigned char*>(bytes.data());
  io.size = bytes.size();
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &io, OnError, OnWarning);
  if (png == nullptr) return InternalError(std::string(name) + ": libpng cannot start");
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    return InternalError(std::string(name) + ": libpng cannot start");
  }
  png_set_read_fn(png, &io, ReadBytes);
  // The decoded size is checked before anything is allocated for it.
  png_set_user_limits(png, 0x7fffffff, 0x7fffffff);
  DecodedImage image;
  std::vector<uint8_t> raw;
  std::vector<png_bytep> rows;
  PngHeader header;
  Status status = Status::Ok();
  if (!ReadPngHeader(png, info, &header)) {
    status = DataLossError(std::string(name) + ": cannot decode the PNG: " + io.error);
  } else {
    const int sample_bytes = header.bit_depth == 16 ? 2 : 1;
    status = CheckLimits(header.width, header.height, int64_t{header.channels} * sample_bytes,
                         limits, name);
    if (status.ok() && header.bit_depth != 8 && header.bit_depth != 16) {
      status = DataLossError(std::string(name) + ": unsupported PNG bit depth " +
                             std::to_string(header.bit_depth));
    }
    if (status.ok()) {
      const size_t row_bytes = size_t{header.width} * header.channels * sample_bytes;
      raw.resize(row_bytes * header.height);
      rows.resize(header.height);
      for (png_uint_32 r = 0; r < header.height; ++r) rows[r] = raw.data() + r * row_bytes;
      if (!ReadPngRows(png, rows.data())) {
        status = DataLossError(std::string(name) + ": cannot decode the PNG: " + io.error);
      }
    }
  }
  png_destroy_read_struct(&png, &info, nullptr);
  if (!status.ok()) return status;
  image.width = static_cast<int>(header.width);
  image.height = static_cast<int>(header.height);
  image.channels = header.channels;
  image.bit_depth = header.bit_depth;
  const size_t n = size_t{header.width} * header.height * header.channels;
  image.samples.resize(n);
  if (header.bit_depth == 16) {
    std::memcpy(image.samples.data(), raw.data(), n * 2);
  } else {
    for (size_t k = 0; k < n; ++k) image.samples[k] = raw[k];
  }
  return image;
}

// ---------------------------------------------------------------------------
// Binary Netpbm: "P5" (gray) or "P6" (RGB), width, height, maxval as decimals
// separated by whitespace and '#' comments, one whitespace byte, then the
// samples (big-endian 16-bit when maxval > 255).

std::optional<int64_t> PnmField(std::string_view bytes, size_t* at) {
  size_t i = *at;
  while (i < bytes.size()) {
    if (bytes[i] == '#') {
      while (i < bytes.size() && bytes[i] != '\n') ++i;
    } else if (std::isspace(static_cast<unsigned char>(bytes[i]))) {
      ++i;
    } else {
      break;
    }
  }
  int64_t v = 0;
  const size_t start = i;
  while (i < bytes.size() && std::isdigit(static_cast<unsigned char>(bytes[i])) && i - start < 10) {
    v = v * 10 + (bytes[i] - '0');
    ++i;
  }
  if (i == start || (i < bytes.size() && std::isdigit(static_cast<unsigned char>(bytes[i])))) {
    return std::nullopt;
  }
  *at = i;
  return v;
}

Result<DecodedImage> DecodePnm(std::string_view bytes, std::string_view name,
                               const DecodeLimits& limits) {
  const int channels = bytes[1] == '6' ? 3 : 1;
  size_t at = 2;
  const std::optional<int64_t> width = PnmField(bytes, &at);
  const std::optional<int64_t> height = width ? PnmField(bytes, &at) : std::nullopt;
  const std::optional<int64_t> maxval = height ? PnmField(bytes, &at) : std::nullopt;
  if (!maxval || at >= bytes.size() || !std::isspace(static_cast<unsigned char>(bytes[at]))) {
    return DataLossError(std::string(name) +
                         ": malformed Netpbm header (expected width, height and maxval)");
  }
  ++at;
  if (*maxval < 1 || *maxval > 65535) {
    return DataLossError(std::string(name) + ": Netpbm maxval " + std::to_string(*maxval) +
                         " outside 1..65535");
  }
  const int sample_bytes = *maxval > 255 ? 2 : 1;
  CARTO_RETURN_IF_ERROR(
      CheckLimits(*width, *height, int64_t{channels} * sample_bytes, limits, name));
  const size_t n = static_cast<size_t>(*width * *height * channels);
  if (bytes.size() - at < n * sample_bytes) {
    return DataLossError(std::string(name) + ": Netpbm file truncated (" +
                         std::to_string(bytes.size() - at) + " bytes of samples, expected " +
                         std::to_string(n * sample_bytes) + ")");
  }
  DecodedImage image;
  image.width = static_cast<int>(*width);
  image.height = static_cast<int>(*height);
  image.channels = channels;
  image.bit_depth = 8 * sample_bytes;
  image.samples.resize(n);
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data() + at);
  // Samples are scaled to the full range when maxval is not 255 / 65535, as
  // OpenCV's reader did.
  const uint32_t full = sample_bytes == 2 ? 65535 : 255;
  for (size_t k = 0; k < n; ++k) {
    uint32_t v = sample_bytes == 2 ? (uint32_t{p[2 * k]} << 8) | p[2 * k + 1] : p[k];
    if (v > static_cast<uint32_t>(*maxval)) v = static_cast<uint32_t>(*maxval);
    if (static_cast<uint32_t>(*maxval) != full) {
      v = (v * full + static_cast<uint32_t>(*maxval) / 2) / static_cast<uint32_t>(*maxval);
    }
    image.samples[k] = static_cast<uint16_t>(v);
  }
  return image;
}

}  // namespace

bool IsPng(std::string_view bytes) {
  return bytes.size() >= 8 &&
         png_sig_cmp(reinterpret_cast<png_const_bytep>(bytes.data()), 0, 8) == 0;
}

Result<DecodedImage> DecodeImage(std::string_view bytes, std::string_view name,
                                 const DecodeLimits& limits) {
  if (IsPng(bytes)) return DecodePng(bytes, name, limits);
  if (bytes.size() >= 2 && bytes[0] == 'P' && (bytes[1] == '5' || bytes[1] == '6')) {
    return DecodePnm(bytes, name, limits);
  }
  if (bytes.size() >= 2 && bytes[0] == 'P' && bytes[1] >= '1' && bytes[1] <= '7') {
    return DataLossError(std::string(name) + ": Netpbm type P" + std::string(1, bytes[1]) +
                         " is not supported (only binary P5 gray and P6 colour)");
  }
  return DataLossError(std::string(name) +
                       ": unsupported image format (PNG and binary PGM/PPM are read)");
}

Result<std::string> EncodePng8(int width, int height, int channels, const uint8_t* data,
                               size_t row_stride, PixelOrder order) {
  if (width <= 0 || height <= 0) {
    return InvalidArgumentError("PNG: empty image (" + std::to_string(width) + " x " +
                                std::to_string(height) + ")");
  }
  if (channels != 1 && channels != 3 && channels != 4) {
    return InvalidArgumentError("PNG: " + std::to_string(channels) +
                                " channels (1, 3 or 4 are written)");
  }
  if (row_stride < size_t{static_cast<unsigned>(width)} * channels || data == nullptr) {
    return InvalidArgumentError("PNG: row stride " + std::to_string(row_stride) +
                                " bytes is shorter than a row");
  }
  std::string out;
  PngIo io;
  io.out = &out;
  std::vector<png_bytep> rows(static_cast<size_t>(height));
  for (int r = 0; r < height; ++r) {
    rows[r] = const_cast<png_bytep>(data + static_cast<size_t>(r) * row_stride);
  }
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &io, OnError, OnWarning);
  if (png == nullptr) return InternalError("PNG: libpng cannot start");
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    return InternalError("PNG: libpng cannot start");
  }
  png_set_write_fn(png, &io, WriteBytes, Flush);
  const bool ok = WritePngImage(png, info, width, height, channels, order, rows.data());
  png_destroy_write_struct(&png, &info);
  if (!ok) return InternalError(std::string("PNG encoding failed: ") + io.error);
  return out;
}

}  // namespace cartomatic::io
