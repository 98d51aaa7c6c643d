#include "shared/io/ros_map.h"

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <filesystem>
#include <optional>
#include <vector>

#include "shared/core/map_tiles.h"
#include "shared/io/file_util.h"
#include "shared/io/image_codec.h"
#include "shared/io/text_fields.h"

namespace cartomatic::io {
namespace {

// map_saver's gray levels; 205 reads back as p = 0.196078..., just above the
// free_thresh of 0.196 it writes, hence unknown.
constexpr uint8_t kOccupiedGray = 0;
constexpr uint8_t kFreeGray = 254;
constexpr uint8_t kUnknownGray = 205;

// ---------------------------------------------------------------------------
// YAML.

std::string At(std::string_view source, const YAML::Mark& mark) {
  if (mark.is_null()) return std::string(source);
  return StrCat({source, ":", std::to_string(mark.line + 1)});
}

Status FieldError(StatusCode code, std::string_view source, const YAML::Mark& mark,
                  std::string_view field, const std::string& problem) {
  return Status(code, StrCat({At(source, mark), ": field '", field, "': ", problem}));
}

// Reads map[field] as a finite number; `fallback` makes the field optional.
Result<double> ReadNumber(const YAML::Node& map, std::string_view source, const char* field,
                          std::optional<double> fallback) {
  const YAML::Node node = map[field];
  if (!node) {
    if (fallback) return *fallback;
    return FieldError(StatusCode::kDataLoss, source, map.Mark(), field, "missing (required)");
  }
  if (!node.IsScalar()) {
    return FieldError(StatusCode::kDataLoss, source, node.Mark(), field,
                      "expected a number, got a list or a mapping");
  }
  const std::optional<double> value = ParseDouble(node.Scalar());
  if (!value) {
    return FieldError(StatusCode::kDataLoss, source, node.Mark(), field,
                      StrCat({"not a number: '", node.Scalar(), "'"}));
  }
  if (!std::isfinite(*value)) {
    return FieldError(StatusCode::kInvalidArgument, source, node.Mark(), field,
                      StrCat({"must be finite, got '", node.Scalar(), "'"}));
  }
  return *value;
}

Result<RosMapMetadata> ParseRoot(const YAML::Node& root, std::string_view source) {
  if (!root.IsMap()) {
    return DataLossError(At(source, root.Mark()) + ": expected a YAML mapping of map fields");
  }
  RosMapMetadata meta;

  const YAML::Node image = root["image"];
  if (!image) {
    return FieldError(StatusCode::kDataLoss, source, root.Mark(), "image", "missing (required)");
  }
  if (!image.IsScalar() || image.Scalar().empty()) {
    return FieldError(StatusCode::kDataLoss, source, image.Mark(), "image", "expected a file name");
  }
  meta.image = image.Scalar();

  const Result<double> resolution = ReadNumber(root, source, "resolution", std::nullopt);
  if (!resolution.ok()) return resolution.status();
  if (!(*resolution > 0.0)) {
    return FieldError(StatusCode::kInvalidArgument, source, root["resolution"].Mark(), "resolution",
                      StrCat({"must be > 0 metres per pixel, got ", root["resolution"].Scalar()}));
  }
  if (*resolution < kMinMapResolution || *resolution > kMaxMapResolution) {
    return FieldError(StatusCode::kInvalidArgument, source, root["resolution"].Mark(), "resolution",
                      StrCat({"implausible resolution ", root["resolution"].Scalar(),
                              " (allowed: ", FormatDouble(kMinMapResolution), " to ",
                              FormatDouble(kMaxMapResolution), " metres per pixel)"}));
  }
  meta.resolution = *resolution;

  const YAML::Node origin = root["origin"];
  if (!origin) {
    return FieldError(StatusCode::kDataLoss, source, root.Mark(), "origin", "missing (required)");
  }
  if (!origin.IsSequence() || origin.size() != 3) {
    return FieldError(StatusCode::kDataLoss, source, origin.Mark(), "origin",
                      "expected a list of 3 numbers [x, y, yaw]");
  }
  for (int k = 0; k < 3; ++k) {
    const YAML::Node item = origin[k];
    const std::optional<double> v = item.IsScalar() ? ParseDouble(item.Scalar()) : std::nullopt;
    if (!v || !std::isfinite(*v)) {
      return FieldError(StatusCode::kDataLoss, source, item.Mark(), "origin",
                        StrCat({"element ", std::to_string(k), " is not a finite number"}));
    }
    if (k < 2 && std::abs(*v) > kMaxAbsMapOrigin) {
      return FieldError(StatusCode::kInvalidArgument, source, item.Mark(), "origin",
                        StrCat({"implausible ", k == 0 ? "x " : "y ", item.Scalar(),
                                " (allowed: |origin| <= ", FormatDouble(kMaxAbsMapOrigin), " m)"}));
    }
    meta.origin[k] = *v;
  }
  if (meta.origin.z() != 0.0) {
    return FieldError(StatusCode::kInvalidArgument, source, origin.Mark(), "origin",
                      StrCat({"yaw ", origin[2].Scalar(),
                              " is not supported: grids are axis-aligned, rotate the image "
                              "instead"}));
  }

  if (const YAML::Node negate = root["negate"]) {
    bool b = false;
    const std::optional<int64_t> i = negate.IsScalar() ? ParseInt(negate.Scalar()) : std::nullopt;
    if (i && (*i == 0 || *i == 1)) {
      meta.negate = *i == 1;
    } else if (negate.IsScalar() && YAML::convert<bool>::decode(negate, b)) {
      meta.negate = b;
    } else {
      return FieldError(StatusCode::kDataLoss, source, negate.Mark(), "negate",
                        "expected 0, 1, true or false");
    }
  }

  const Result<double> occupied = ReadNumber(root, source, "occupied_thresh", 0.65);
  if (!occupied.ok()) return occupied.status();
  const Result<double> free = ReadNumber(root, source, "free_thresh", 0.196);
  if (!free.ok()) return free.status();
  meta.occupied_thresh = *occupied;
  meta.free_thresh = *free;
  if (meta.occupied_thresh < 0.0 || meta.occupied_thresh > 1.0) {
    return FieldError(StatusCode::kInvalidArgument, source, root["occupied_thresh"].Mark(),
                      "occupied_thresh",
                      StrCat({"must be in [0, 1], got ", FormatDouble(*occupied)}));
  }
  if (meta.free_thresh < 0.0 || meta.free_thresh > 1.0) {
    return FieldError(StatusCode::kInvalidArgument, source, root["free_thresh"].Mark(),
                      "free_thresh", StrCat({"must be in [0, 1], got ", FormatDouble(*free)}));
  }
  if (meta.free_thresh >= meta.occupied_thresh) {
    const YAML::Node node = root["free_thresh"];
    return FieldError(StatusCode::kInvalidArgument, source, node ? node.Mark() : root.Mark(),
                      "free_thresh",
                      StrCat({"must be below occupied_thresh (", FormatDouble(meta.occupied_thresh),
                              "), got ", FormatDouble(meta.free_thresh)}));
  }

  if (const YAML::Node mode = root["mode"]) {
    const std::string name = mode.IsScalar() ? mode.Scalar() : "";
    if (name == "trinary") {
      meta.mode = RosMapMetadata::Mode::kTrinary;
    } else if (name == "scale") {
      meta.mode = RosMapMetadata::Mode::kScale;
    } else if (name == "raw") {
      meta.mode = RosMapMetadata::Mode::kRaw;
    } else {
      return FieldError(StatusCode::kInvalidArgument, source, mode.Mark(), "mode",
                        StrCat({"unknown mode '", name, "' (expected trinary, scale or raw)"}));
    }
  }
  return meta;
}

// ---------------------------------------------------------------------------
// Image headers: the size, read before decoding so that a hostile or corrupt
// header cannot make us allocate gigabytes.

struct ImageSize {
  int64_t width = 0;
  int64_t height = 0;
  int64_t bytes_per_pixel = 1;  // Decoded: channels x bytes per channel.
};

constexpr size_t kHeaderProbeBytes = 4096;

// PNG: 8-byte signature, then the IHDR chunk (length, "IHDR", width, height).
std::optional<Result<ImageSize>> PngSize(std::string_view head, const std::string& path) {
  static constexpr std::array<unsigned char, 8> kSignature = {0x89, 'P',  'N',  'G',
                                                              '\r', '\n', 0x1a, '\n'};
  if (head.size() < kSignature.size() ||
      !std::equal(kSignature.begin(), kSignature.end(), head.begin(),
                  [](unsigned char a, char b) { return a == static_cast<unsigned char>(b); })) {
    return std::nullopt;
  }
  if (head.size() < 24 || head.substr(12, 4) != "IHDR") {
    return Result<ImageSize>(DataLossError(path + ": PNG without an IHDR header"));
  }
  auto be32 = [&](size_t at) {
    int64_t v = 0;
    for (size_t k = 0; k < 4; ++k) v = (v << 8) | static_cast<unsigned char>(head[at + k]);
    return v;
  };
  // IHDR bit depth (byte 24) and colour type (byte 25); OpenCV decodes a
  // palette to BGR and keeps 16-bit samples.
  int64_t channels = 4;
  int64_t sample_bytes = 2;
  if (head.size() >= 26) {
    sample_bytes = static_cast<unsigned char>(head[24]) == 16 ? 2 : 1;
    switch (static_cast<unsigned char>(head[25])) {
      case 0:
        channels = 1;
        break;
      case 2:
      case 3:
        channels = 3;
        break;
      case 4:
        channels = 2;
        break;
      default:
        channels = 4;
    }
  }
  return Result<ImageSize>(ImageSize{be32(16), be32(20), channels * sample_bytes});
}

// Netpbm (PBM/PGM/PPM, ASCII or binary; not PAM): "P1".."P6" then width and height as
// whitespace-separated decimals, with '#' comments to the end of the line.
std::optional<Result<ImageSize>> PnmSize(std::string_view head, const std::string& path) {
  if (head.size() < 2 || head[0] != 'P' || head[1] < '1' || head[1] > '6') return std::nullopt;
  size_t i = 2;
  std::array<int64_t, 2> dims{};
  for (int64_t& dim : dims) {
    while (i < head.size()) {
      if (head[i] == '#') {
        while (i < head.size() && head[i] != '\n') ++i;
      } else if (std::isspace(static_cast<unsigned char>(head[i]))) {
        ++i;
      } else {
        break;
      }
    }
    const size_t start = i;
    while (i < head.size() && std::isdigit(static_cast<unsigned char>(head[i]))) ++i;
    const std::optional<int64_t> v =
        i > start && i - start <= 12 ? ParseInt(head.substr(start, i - start)) : std::nullopt;
    if (!v) {
      return Result<ImageSize>(
          DataLossError(path + ": malformed Netpbm header (expected width and height)"));
    }
    dim = *v;
  }
  // Colour for P3/P6; 16-bit samples assumed (maxval is not read): an upper bound.
  const int64_t channels = head[1] == '3' || head[1] == '6' ? 3 : 1;
  return Result<ImageSize>(ImageSize{dims[0], dims[1], channels * 2});
}

// The size from the header, or nullopt for formats we do not probe.
Result<std::optional<ImageSize>> ProbeImageSize(const std::string& path,
                                                const LoadOptions& options) {
  Result<ReadOnlyFile> file = OpenRegularFile(path, options.max_image_file_bytes);
  if (!file.ok()) return file.status();
  std::string head(kHeaderProbeBytes, '\0');
  size_t have = 0;
  while (have < head.size()) {
    const ssize_t n = ::read(file->fd(), head.data() + have, head.size() - have);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return UnavailableError(path + ": cannot read the image");
    if (n == 0) break;
    have += static_cast<size_t>(n);
  }
  head.resize(have);
  for (auto probe : {&PngSize, &PnmSize}) {
    if (std::optional<Result<ImageSize>> size = probe(head, path)) {
      if (!size->ok()) return size->status();
      return std::optional<ImageSize>(**size);
    }
  }
  return std::optional<ImageSize>();
}

Status CheckSize(const ImageSize& size, const LoadOptions& options, const std::string& path) {
  if (size.width <= 0 || size.height <= 0) {
    return DataLossError(path + ": image of " + std::to_string(size.width) + "x" +
                         std::to_string(size.height) + " pixels");
  }
  if (size.width > options.max_cells / size.height) {
    return OutOfRangeError(path + ": image of " + std::to_string(size.width) + "x" +
                           std::to_string(size.height) + " pixels exceeds the limit of " +
                           std::to_string(options.max_cells) + " cells");
  }
  // width x height <= max_cells here, so the product below does not overflow
  // for any sane max_cells.
  if (size.width * size.height > options.max_decoded_bytes / size.bytes_per_pixel) {
    return OutOfRangeError(path + ": image of " + std::to_string(size.width) + "x" +
                           std::to_string(size.height) + " pixels at " +
                           std::to_string(size.bytes_per_pixel) +
                           " bytes per pixel exceeds the decoding limit of " +
                           std::to_string(options.max_decoded_bytes) + " bytes");
  }
  return Status::Ok();
}

// ---------------------------------------------------------------------------
// Pixels to occupancy.

struct PixelReader {
  int color_channels = 1;
  int alpha_channel = -1;  // -1: opaque image.
  double max_value = 255.0;
};

void Convert(const DecodedImage& image, const PixelReader& reader, const RosMapMetadata& meta,
             Grid2D<uint8_t>* grid) {
  const int channels = image.channels;
  const double range = meta.occupied_thresh - meta.free_thresh;
  for (int row = 0; row < image.height; ++row) {
    const uint16_t* pixel = image.row(row);
    const int j = image.height - 1 - row;  // Row 0 is the top of the map.
    for (int i = 0; i < image.width; ++i, pixel += channels) {
      double sum = 0.0;
      for (int c = 0; c < reader.color_channels; ++c) sum += pixel[c];
      double shade = sum / reader.color_channels;  // In [0, max_value].
      if (meta.negate) shade = reader.max_value - shade;
      uint8_t value = kUnknownCell;
      if (meta.mode == RosMapMetadata::Mode::kRaw) {
        const long raw = std::lround(shade * 255.0 / reader.max_value);
        value = raw <= 100 ? static_cast<uint8_t>(raw) : kUnknownCell;
      } else {
        const double p = (reader.max_value - shade) / reader.max_value;
        const bool opaque =
            reader.alpha_channel < 0 || pixel[reader.alpha_channel] == reader.max_value;
        if (p > meta.occupied_thresh) {
          value = 100;
        } else if (p < meta.free_thresh) {
          value = 0;
        } else if (meta.mode == RosMapMetadata::Mode::kScale && opaque) {
          value = static_cast<uint8_t>(std::lround(100.0 * (p - meta.free_thresh) / range));
        }
      }
      grid->at(i, j) = value;
    }
  }
}

Result<Grid2D<uint8_t>> DecodeOccupancy(const std::string& path, const RosMapMetadata& meta,
                                        const LoadOptions& options) {
  const Result<std::optional<ImageSize>> header = ProbeImageSize(path, options);
  if (!header.ok()) return header.status();
  if (header->has_value()) CARTO_RETURN_IF_ERROR(CheckSize(**header, options, path));

  const Result<std::string> bytes = ReadFileToString(path, options.max_image_file_bytes);
  if (!bytes.ok()) return bytes.status();
  DecodeLimits decode_limits;
  decode_limits.max_pixels = options.max_cells;
  decode_limits.max_decoded_bytes = options.max_decoded_bytes;
  const Result<DecodedImage> decoded = DecodeImage(*bytes, path, decode_limits);
  if (!decoded.ok()) return decoded.status();
  const DecodedImage& image = *decoded;
  if (header->has_value() &&
      (image.width != (*header)->width || image.height != (*header)->height)) {
    return DataLossError(path + ": decoded size differs from the header");
  }
  CARTO_RETURN_IF_ERROR(CheckSize(
      ImageSize{image.width, image.height, int64_t{image.channels} * (image.bit_depth / 8)},
      options, path));

  PixelReader reader;
  switch (image.channels) {
    case 1:
      reader = {1, -1};
      break;
    case 2:
      reader = {1, 1};
      break;  // Gray + alpha.
    case 3:
      reader = {3, -1};
      break;
    case 4:
      reader = {3, 3};
      break;  // RGBA.
    default:
      return DataLossError(path + ": unsupported image with " + std::to_string(image.channels) +
                           " channels");
  }
  const Result<MapLimits> limits = MapLimits::Create(meta.resolution, meta.origin.head<2>(),
                                                     image.width, image.height, options.max_cells);
  if (!limits.ok()) return limits.status().WithContext(path);
  Grid2D<uint8_t> grid(*limits, kUnknownCell);
  reader.max_value = image.max_value();
  Convert(image, reader, meta, &grid);
  return grid;
}

// ---------------------------------------------------------------------------
// Writing.

// The gray image, row 0 at the top; kInvalidArgument on values that are neither
// a percent nor kUnknownCell.
Result<std::vector<uint8_t>> ToGray(const Grid2D<uint8_t>& occupancy, const WriteOptions& options) {
  CARTO_CHECK(0 <= options.free_max_percent &&
              options.free_max_percent < options.occupied_min_percent &&
              options.occupied_min_percent <= 100);
  if (occupancy.width() <= 0 || occupancy.height() <= 0) {
    return InvalidArgumentError("cannot write an empty map");
  }
  std::vector<uint8_t> gray(static_cast<size_t>(occupancy.width()) * occupancy.height());
  for (int j = 0; j < occupancy.height(); ++j) {
    uint8_t* out =
        gray.data() + static_cast<size_t>(occupancy.height() - 1 - j) * occupancy.width();
    for (int i = 0; i < occupancy.width(); ++i) {
      const uint8_t v = occupancy.at(i, j);
      if (v == kUnknownCell) {
        out[i] = kUnknownGray;
      } else if (v > 100) {
        return InvalidArgumentError(
            StrCat({"cell (", std::to_string(i), ", ", std::to_string(j), ") holds ",
                    std::to_string(v), ", neither a percent nor kUnknownCell"}));
      } else if (v >= options.occupied_min_percent) {
        out[i] = kOccupiedGray;
      } else if (v <= options.free_max_percent) {
        out[i] = kFreeGray;
      } else {
        out[i] = kUnknownGray;
      }
    }
  }
  return gray;
}

// A double-quoted YAML scalar; the caller has rejected control characters.
std::string YamlQuoted(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace

Result<RosMapMetadata> ParseRosMapYaml(std::string_view text, std::string_view source_name) {
  // yaml-cpp reports every problem by throwing; none may leave the adapter.
  try {
    return ParseRoot(YAML::Load(std::string(text)), source_name);
  } catch (const YAML::Exception& e) {
    return DataLossError(At(source_name, e.mark) + ": invalid YAML: " + e.msg);
  }
}

Result<LoadedMap> LoadRosMap(const std::string& yaml_path, const LoadOptions& options) {
  const Result<std::string> text = ReadFileToString(yaml_path, options.max_yaml_file_bytes);
  if (!text.ok()) return text.status();
  Result<RosMapMetadata> meta = ParseRosMapYaml(*text, yaml_path);
  if (!meta.ok()) return meta.status();

  std::filesystem::path image_path(meta->image);
  if (image_path.is_relative()) {
    image_path = std::filesystem::path(yaml_path).parent_path() / image_path;
  }
  std::error_code ec;
  if (!std::filesystem::exists(image_path, ec)) {
    return NotFoundError(yaml_path + ": field 'image': file " + image_path.string() + " not found");
  }
  Result<Grid2D<uint8_t>> grid = DecodeOccupancy(image_path.string(), *meta, options);
  if (!grid.ok()) return grid.status().WithContext("map " + yaml_path);
  return LoadedMap{std::move(meta).value(), image_path.string(), std::move(grid).value()};
}

Result<EncodedRosMap> EncodeRosMap(const std::string& basename, const Grid2D<uint8_t>& occupancy,
                                   const WriteOptions& options) {
  if (basename.empty() || basename.find('/') != std::string::npos ||
      std::any_of(basename.begin(), basename.end(),
                  [](char c) { return static_cast<unsigned char>(c) < 0x20; })) {
    return InvalidArgumentError("map basename '" + basename +
                                "' must be a non-empty file name without '/'");
  }
  const Result<std::vector<uint8_t>> gray = ToGray(occupancy, options);
  if (!gray.ok()) return gray.status().WithContext("writing map " + basename);

  EncodedRosMap out;
  const std::string pgm_name = basename + ".pgm";
  out.pgm = StrCat({"P5\n# CREATOR: cartomatic WriteRosMap ",
                    FormatDouble(occupancy.limits().resolution()), " m/pix\n",
                    std::to_string(occupancy.width()), " ", std::to_string(occupancy.height()),
                    "\n255\n"});
  out.pgm.append(reinterpret_cast<const char*>(gray->data()), gray->size());

  const Eigen::Vector2d& origin = occupancy.limits().origin();
  out.yaml = StrCat({"image: ", YamlQuoted(pgm_name),
                     "\nmode: trinary\nresolution: ", FormatDouble(occupancy.limits().resolution()),
                     "\norigin: [", FormatDouble(origin.x()), ", ", FormatDouble(origin.y()),
                     ", 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"});
  return out;
}

Status WriteRosMap(const std::string& dir, const std::string& basename,
                   const Grid2D<uint8_t>& occupancy, const WriteOptions& options) {
  Result<EncodedRosMap> encoded = EncodeRosMap(basename, occupancy, options);
  if (!encoded.ok()) return encoded.status();
  const std::filesystem::path folder(dir);
  CARTO_RETURN_IF_ERROR(WriteFileAtomically((folder / (basename + ".pgm")).string(), encoded->pgm));
  return WriteFileAtomically((folder / (basename + ".yaml")).string(), encoded->yaml);
}

Result<std::string> EncodePng(const Grid2D<uint8_t>& occupancy, const WriteOptions& options) {
  const Result<std::vector<uint8_t>> gray = ToGray(occupancy, options);
  if (!gray.ok()) return gray.status();
  return EncodePng8(occupancy.width(), occupancy.height(), 1, gray->data(),
                    static_cast<size_t>(occupancy.width()));
}

Status WritePng(const std::string& path, const Grid2D<uint8_t>& occupancy,
                const WriteOptions& options) {
  Result<std::string> png = EncodePng(occupancy, options);
  if (!png.ok()) return png.status().WithContext(path);
  return WriteFileAtomically(path, *png);
}

}  // namespace cartomatic::io
