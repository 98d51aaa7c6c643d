#include "shared/io/ply_writer.h"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>

#include "shared/io/file_util.h"
#include "shared/io/text_fields.h"

namespace cartomatic::io {
namespace {

constexpr size_t kBinaryPointBytes = 3 * sizeof(float) + 3;

std::string Header(size_t count, PlyFormat format) {
  return StrCat({"ply\nformat ", format == PlyFormat::kAscii ? "ascii" : "binary_little_endian",
                 " 1.0\ncomment written by cartomatic\nelement vertex ", std::to_string(count),
                 "\nproperty float x\nproperty float y\nproperty float z\n"
                 "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n"});
}

void AppendFloat(float v, std::string* out) {
  std::array<char, 32> buffer;
  const auto [end, ec] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), v);
  CARTO_CHECK(ec == std::errc());  // 32 characters hold any float.
  out->append(buffer.data(), end);
}

void AppendLittleEndian(float v, std::string* out) {
  std::array<char, sizeof(float)> bytes;
  std::memcpy(bytes.data(), &v, sizeof(float));
  if constexpr (std::endian::native == std::endian::big) std::reverse(bytes.begin(), bytes.end());
  out->append(bytes.data(), bytes.size());
}

}  // namespace

Status WritePly(const std::string& path, std::span<const ColoredPoint> points, PlyFormat format) {
  for (size_t k = 0; k < points.size(); ++k) {
    const ColoredPoint& p = points[k];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      return InvalidArgumentError(path + ": point " + std::to_string(k) +
                                  " has a non-finite coordinate");
    }
  }
  std::string out = Header(points.size(), format);
  if (format == PlyFormat::kAscii) {
    out.reserve(out.size() + points.size() * 40);
    for (const ColoredPoint& p : points) {
      AppendFloat(p.x, &out);
      out += ' ';
      AppendFloat(p.y, &out);
      out += ' ';
      AppendFloat(p.z, &out);
      out +=
          ' ' + std::to_string(p.r) + ' ' + std::to_string(p.g) + ' ' + std::to_string(p.b) + '\n';
    }
  } else {
    out.reserve(out.size() + points.size() * kBinaryPointBytes);
    for (const ColoredPoint& p : points) {
      AppendLittleEndian(p.x, &out);
      AppendLittleEndian(p.y, &out);
      AppendLittleEndian(p.z, &out);
      out += static_cast<char>(p.r);
      out += static_cast<char>(p.g);
      out += static_cast<char>(p.b);
    }
  }
  return WriteFileAtomically(path, out);
}

}  // namespace cartomatic::io
