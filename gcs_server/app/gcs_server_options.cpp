#include "gcs_server/app/gcs_server_options.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <utility>

#include "shared/dds/participant.h"

namespace cartomatic::gcs {
namespace {

// A key as an error message may show it: at most 64 bytes (cut at a UTF-8
// character boundary), control characters as '?'. A config's key is
// whatever the file holds, a megabyte or an escape sequence included.
std::string Printable(std::string_view key) {
  constexpr size_t kMax = 64;
  size_t n = std::min(key.size(), kMax);
  if (n < key.size()) {
    while (n > 0 && (static_cast<unsigned char>(key[n]) & 0xC0) == 0x80) --n;
  }
  std::string out(key.substr(0, n));
  for (char& c : out) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) c = '?';
  }
  if (n < key.size()) out += "...";
  return out;
}

std::string FlagOf(std::string_view key) {
  std::string flag = "--" + std::string(key);
  std::replace(flag.begin() + 2, flag.end(), '_', '-');
  return flag;
}

// Fits in an int: checked before the narrowing get<int>(), since 4294975376
// would wrap to 8080.
bool FitsInt32(const nlohmann::json& v) {
  return v.is_number_unsigned() ? v.get<uint64_t>() <= static_cast<uint64_t>(INT32_MAX)
                                : v.get<int64_t>() >= INT32_MIN && v.get<int64_t>() <= INT32_MAX;
}

}  // namespace

Result<GcsServerOptions> ApplyGcsServerConfig(std::string_view text, std::string_view source,
                                              GcsServerOptions options, const FlagGiven& given) {
  const std::string where(source);
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) {
    // Also numbers beyond a double (1e999) and strings that are not UTF-8.
    return InvalidArgumentError(where + ": not valid JSON");
  }
  if (!j.is_object()) return InvalidArgumentError(where + ": not a JSON object");
  for (const auto& item : j.items()) {
    // Not a structured binding: clang-14 refuses to capture one in a lambda.
    const std::string& key = item.key();
    const nlohmann::json& value = item.value();
    auto wrong = [&](std::string_view what) {
      return InvalidArgumentError(where + ": key '" + Printable(key) + "': expected " +
                                  std::string(what));
    };
    std::string* text_option = key == "bind"         ? &options.bind
                               : key == "data_dir"   ? &options.data_dir
                               : key == "web_root"   ? &options.web_root
                               : key == "map_extent" ? &options.map_extent
                               : key == "floor_plan" ? &options.floor_plan
                                                     : nullptr;
    int* int_option = key == "port"              ? &options.port
                      : key == "domain"          ? &options.domain
                      : key == "io_threads"      ? &options.io_threads
                      : key == "batch_window_ms" ? &options.batch_window_ms
                                                 : nullptr;
    double* number_option = key == "reference_area"     ? &options.reference_area
                            : key == "tick_hz"          ? &options.tick_hz
                            : key == "fleet_hz"         ? &options.fleet_hz
                            : key == "max_map_cells"    ? &options.max_map_cells
                            : key == "map3d_max_points" ? &options.map3d_max_points
                                                        : nullptr;
    const bool known = text_option != nullptr || int_option != nullptr ||
                       number_option != nullptr || key == "in_memory" || key == "allow_origin" ||
                       key == "object_top_view" || key == "no_object_height_gate";
    if (!known) return InvalidArgumentError(where + ": unknown key '" + Printable(key) + "'");
    if (given && given(FlagOf(key))) continue;  // Given on the command line: the flag wins.
    if (text_option != nullptr) {
      if (!value.is_string()) return wrong("a string");
      *text_option = value.get<std::string>();
    } else if (int_option != nullptr) {
      if (!value.is_number_integer()) return wrong("an integer");
      if (!FitsInt32(value)) return wrong("an integer within 32 bits");
      // -1 means "not given" for the domain: a config's own value is checked here.
      if (key == "domain" &&
          (value.get<int64_t>() < 0 || value.get<int64_t>() > dds::kMaxDomainId)) {
        return wrong("a DDS domain id in 0.." + std::to_string(dds::kMaxDomainId));
      }
      *int_option = value.get<int>();
    } else if (number_option != nullptr) {
      if (!value.is_number()) return wrong("a number");
      *number_option = value.get<double>();
    } else if (key == "in_memory" || key == "object_top_view" || key == "no_object_height_gate") {
      if (!value.is_boolean()) return wrong("true or false");
      (key == "in_memory"         ? options.in_memory
       : key == "object_top_view" ? options.object_top_view
                                  : options.no_object_height_gate) = value.get<bool>();
    } else {  // allow_origin: one origin or a list, as the repeatable flag.
      std::vector<std::string> origins;
      if (value.is_string()) {
        origins.push_back(value.get<std::string>());
      } else if (value.is_array() &&
                 std::all_of(value.begin(), value.end(),
                             [](const nlohmann::json& o) { return o.is_string(); })) {
        for (const nlohmann::json& o : value) origins.push_back(o.get<std::string>());
      } else {
        return wrong("a string or an array of strings");
      }
      options.allow_origins = std::move(origins);
    }
  }
  return options;
}

Result<mapping::MapExtent> ParseMapExtent(std::string_view text) {
  const std::string copy(text);  // sscanf needs the terminating NUL.
  double v[4];
  char tail = 0;
  if (copy.find('\0') != std::string::npos ||
      std::sscanf(copy.c_str(), "%lf,%lf,%lf,%lf%c", &v[0], &v[1], &v[2], &v[3], &tail) != 4) {
    return InvalidArgumentError("--map-extent '" + Printable(text) +
                                "': expected XMIN,YMIN,XMAX,YMAX in metres");
  }
  for (double x : v) {
    if (!std::isfinite(x) || std::abs(x) > 1e4) {
      return InvalidArgumentError("--map-extent: coordinates must be finite and within 10 km");
    }
  }
  if (!(v[2] > v[0] && v[3] > v[1])) {
    return InvalidArgumentError("--map-extent: XMAX must exceed XMIN and YMAX exceed YMIN");
  }
  return mapping::MapExtent{Eigen::Vector2d(v[0], v[1]), Eigen::Vector2d(v[2], v[3])};
}

Status ValidateGcsServerOptions(const GcsServerOptions& o) {
  // A NUL inside a path or an address would cut it short in the C calls.
  const std::pair<const char*, const std::string*> paths[] = {{"--bind", &o.bind},
                                                              {"--data-dir", &o.data_dir},
                                                              {"--web-root", &o.web_root},
                                                              {"--floor-plan", &o.floor_plan}};
  for (const auto& [flag, value] : paths) {
    if (value->find('\0') != std::string::npos) {
      return InvalidArgumentError(std::string(flag) + " must not contain a NUL character");
    }
  }
  if (o.bind.empty()) return InvalidArgumentError("--bind must not be empty");
  if (o.data_dir.empty()) return InvalidArgumentError("--data-dir must not be empty");
  if (o.port < 0 || o.port > 65535) return InvalidArgumentError("--port must be 0..65535");
  if (o.domain != -1 && (o.domain < 0 || o.domain > static_cast<int>(dds::kMaxDomainId))) {
    return InvalidArgumentError("--domain must be 0.." + std::to_string(dds::kMaxDomainId));
  }
  if (!(o.reference_area >= 0 && o.reference_area <= 1e9)) {
    return InvalidArgumentError("--reference-area must be in [0, 1e9] m²");
  }
  // At least one tick and one fleet state a minute: a rate near 0 made the
  // loop's period Duration::max() and its next deadline overflow (1e-300 was
  // accepted, 0 too for the fleet), a negative fleet rate a busy loop.
  if (!(o.tick_hz >= 1.0 / 60 && o.tick_hz <= 100)) {
    return InvalidArgumentError("--tick-hz must be in [1/60, 100]");
  }
  if (!(o.fleet_hz >= 1.0 / 60 && o.fleet_hz <= 1000)) {
    return InvalidArgumentError("--fleet-hz must be in [1/60, 1000]");
  }
  for (const std::string& origin : o.allow_origins) {
    const bool scheme = origin.rfind("http://", 0) == 0 || origin.rfind("https://", 0) == 0;
    if (!scheme || origin.back() == '/' ||
        origin.find_first_of(std::string(" ,\0", 3)) != std::string::npos) {
      return InvalidArgumentError("--allow-origin '" + Printable(origin) +
                                  "': expected an origin such as https://app.foxglove.dev "
                                  "(scheme and host, no path or trailing slash)");
    }
  }
  if (o.io_threads < 1 || o.io_threads > 64) {
    return InvalidArgumentError("--io-threads must be 1..64");
  }
  if (o.batch_window_ms < 1) return InvalidArgumentError("--batch-window-ms must be >= 1");
  if (!o.map_extent.empty()) {
    if (Result<mapping::MapExtent> extent = ParseMapExtent(o.map_extent); !extent.ok()) {
      return extent.status();
    }
  }
  if (o.max_map_cells != 0 && !(o.max_map_cells >= 4096 && o.max_map_cells <= 1e9)) {
    return InvalidArgumentError("--max-map-cells must be in [4096, 1e9]");
  }
  if (o.map3d_max_points != -1 && !(o.map3d_max_points >= 0 && o.map3d_max_points <= 1e9 &&
                                    o.map3d_max_points == std::floor(o.map3d_max_points))) {
    return InvalidArgumentError("--map3d-max-points must be an integer in [0, 1e9]");
  }
  return Status::Ok();
}

}  // namespace cartomatic::gcs
