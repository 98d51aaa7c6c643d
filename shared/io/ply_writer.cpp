#include "shared/io/ply_writer.h"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <sstream>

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

Result<std::string> EncodePly(std::span<const ColoredPoint> points, PlyFormat format) {
  for (size_t k = 0; k < points.size(); ++k) {
    const ColoredPoint& p = points[k];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      return InvalidArgumentError("point " + std::to_string(k) + " has a non-finite coordinate");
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
  return out;
}

Status WritePly(const std::string& path, std::span<const ColoredPoint> points, PlyFormat format) {
  Result<std::string> bytes = EncodePly(points, format);
  if (!bytes.ok()) return bytes.status().WithContext(path);
  return WriteFileAtomically(path, *bytes);
}

Result<std::vector<ColoredPoint>> ParsePly(const std::string& bytes) {
  const std::string marker = "end_header\n";
  const size_t end = bytes.find(marker);
  if (bytes.rfind("ply\n", 0) != 0 || end == std::string::npos) {
    return DataLossError("ply: not a PLY file (no 'ply' magic or no end_header)");
  }
  std::istringstream header(bytes.substr(0, end));
  std::vector<std::string> lines;
  for (std::string line; std::getline(header, line);) {
    if (line.rfind("comment", 0) == 0 || line.rfind("obj_info", 0) == 0) continue;
    lines.push_back(line);
  }
  const std::vector<std::string> want_props = {"property float x",     "property float y",
                                               "property float z",     "property uchar red",
                                               "property uchar green", "property uchar blue"};
  if (lines.size() != 3 + want_props.size() || lines[0] != "ply") {
    return DataLossError("ply: header is not a single vertex element with x y z red green blue");
  }
  PlyFormat format;
  if (lines[1] == "format ascii 1.0") {
    format = PlyFormat::kAscii;
  } else if (lines[1] == "format binary_little_endian 1.0") {
    format = PlyFormat::kBinaryLittleEndian;
  } else {
    return DataLossError("ply: unsupported format line '" + lines[1] + "'");
  }
  size_t count = 0;
  {
    const std::string prefix = "element vertex ";
    if (lines[2].rfind(prefix, 0) != 0) return DataLossError("ply: no vertex element");
    const char* first = lines[2].data() + prefix.size();
    const char* last = lines[2].data() + lines[2].size();
    const auto [ptr, ec] = std::from_chars(first, last, count);
    if (ec != std::errc() || ptr != last) {
      return DataLossError("ply: bad vertex count '" + lines[2] + "'");
    }
  }
  for (size_t k = 0; k < want_props.size(); ++k) {
    if (lines[3 + k] != want_props[k]) {
      return DataLossError("ply: property " + std::to_string(k) + " is '" + lines[3 + k] +
                           "', expected '" + want_props[k] + "'");
    }
  }
  const size_t body = end + marker.size();
  std::vector<ColoredPoint> points;
  if (format == PlyFormat::kBinaryLittleEndian) {
    if ((bytes.size() - body) / kBinaryPointBytes < count ||
        bytes.size() - body != count * kBinaryPointBytes) {
      return DataLossError("ply: body holds " + std::to_string(bytes.size() - body) + " bytes, " +
                           std::to_string(count) + " vertices need " +
                           std::to_string(count * kBinaryPointBytes));
    }
    points.resize(count);
    for (size_t k = 0; k < count; ++k) {
      const char* p = bytes.data() + body + k * kBinaryPointBytes;
      float xyz[3];
      for (int a = 0; a < 3; ++a) {
        std::array<char, sizeof(float)> b;
        std::memcpy(b.data(), p + a * sizeof(float), sizeof(float));
        if constexpr (std::endian::native == std::endian::big) std::reverse(b.begin(), b.end());
        std::memcpy(&xyz[a], b.data(), sizeof(float));
      }
      points[k] = {xyz[0],
                   xyz[1],
                   xyz[2],
                   static_cast<uint8_t>(p[12]),
                   static_cast<uint8_t>(p[13]),
                   static_cast<uint8_t>(p[14])};
    }
    return points;
  }
  // An ASCII vertex is six numbers of at least one character and their
  // separators: n vertices need at least 12n - 1 bytes. Checked before the
  // reserve (fuzz6: a header declaring 2e16 vertices made the reserve abort).
  const size_t body_bytes = bytes.size() - body;
  if (count > (body_bytes + 1) / 12) {
    return DataLossError("ply: body holds " + std::to_string(body_bytes) + " bytes, too few for " +
                         std::to_string(count) + " ASCII vertices");
  }
  std::istringstream in(bytes.substr(body));
  points.reserve(count);
  for (size_t k = 0; k < count; ++k) {
    ColoredPoint p;
    int r = 0, g = 0, b = 0;
    if (!(in >> p.x >> p.y >> p.z >> r >> g >> b) || r < 0 || r > 255 || g < 0 || g > 255 ||
        b < 0 || b > 255) {
      return DataLossError("ply: vertex " + std::to_string(k) + " of " + std::to_string(count) +
                           " is missing or malformed");
    }
    p.r = static_cast<uint8_t>(r);
    p.g = static_cast<uint8_t>(g);
    p.b = static_cast<uint8_t>(b);
    points.push_back(p);
  }
  return points;
}

Result<std::vector<ColoredPoint>> ReadPly(const std::string& path) {
  Result<std::string> bytes = ReadFileToString(path);
  if (!bytes.ok()) return bytes.status();
  Result<std::vector<ColoredPoint>> points = ParsePly(*bytes);
  if (!points.ok()) return points.status().WithContext(path);
  return points;
}

}  // namespace cartomatic::io
