// gcs-server's --config file (gcs_server/app/gcs_server_options.h; fuzz7,
// issue 18 §5): the first byte says which flags were "given on the command
// line", the rest is the file's text. Any text gives options or an
// INVALID_ARGUMENT whose message names the file and stays short (a key is
// cut to 64 bytes), never an exception; a given flag's option is never
// changed by the config (flags win); options that pass
// ValidateGcsServerOptions are what the main can use as they are: the port
// fits a uint16_t, both loop periods are positive and finite, the extent
// parses, the caps convert to size_t.
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <string>

#include "gcs_server/app/gcs_server_options.h"
#include "shared/core/time.h"
#include "tests/fuzz/fuzz_check.h"

namespace {

using cartomatic::gcs::GcsServerOptions;

// The flags the selector's bits stand for, with the base value each holds when
// "given", unlike the default so that an overwrite shows.
constexpr const char* kFlags[] = {"--port",     "--data-dir",        "--tick-hz",
                                  "--fleet-hz", "--allow-origin",    "--in-memory",
                                  "--domain",   "--map3d-max-points"};

GcsServerOptions Base(uint8_t given) {
  GcsServerOptions o;
  o.web_root = "web/dist";
  if (given & 1) o.port = 4321;
  if (given & 2) o.data_dir = "given-dir";
  if (given & 4) o.tick_hz = 7;
  if (given & 8) o.fleet_hz = 9;
  if (given & 16) o.allow_origins = {"https://given.example"};
  if (given & 32) o.in_memory = true;
  if (given & 64) o.domain = 101;
  if (given & 128) o.map3d_max_points = 77;
  return o;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cartomatic;
  const fuzz::Selected in = fuzz::Select(data, size);
  const uint8_t given = in.selector;
  const GcsServerOptions base = Base(given);
  const Result<GcsServerOptions> applied =
      gcs::ApplyGcsServerConfig(in.rest, "gcs.json", base, [given](std::string_view flag) {
        for (size_t i = 0; i < std::size(kFlags); ++i) {
          if (flag == kFlags[i]) return ((given >> i) & 1) != 0;
        }
        return false;
      });
  if (!applied.ok()) {
    const Status& s = applied.status();
    FUZZ_CHECK(s.code() == StatusCode::kInvalidArgument);
    FUZZ_CHECK(s.message().rfind("gcs.json: ", 0) == 0);
    FUZZ_CHECK(s.message().size() < 200);
    return 0;
  }
  const GcsServerOptions& o = *applied;
  if (given & 1) FUZZ_CHECK(o.port == base.port);
  if (given & 2) FUZZ_CHECK(o.data_dir == base.data_dir);
  if (given & 4) FUZZ_CHECK(o.tick_hz == base.tick_hz);
  if (given & 8) FUZZ_CHECK(o.fleet_hz == base.fleet_hz);
  if (given & 16) FUZZ_CHECK(o.allow_origins == base.allow_origins);
  if (given & 32) FUZZ_CHECK(o.in_memory == base.in_memory);
  if (given & 64) FUZZ_CHECK(o.domain == base.domain);
  if (given & 128) FUZZ_CHECK(o.map3d_max_points == base.map3d_max_points);

  const Status valid = gcs::ValidateGcsServerOptions(o);
  if (!valid.ok()) {
    FUZZ_CHECK(valid.code() == StatusCode::kInvalidArgument);
    FUZZ_CHECK(valid.message().rfind("--", 0) == 0);  // Names the flag.
    FUZZ_CHECK(valid.message().size() < 300);
    return 0;
  }
  // What the main does with validated options (gcs_server_main.cpp).
  FUZZ_CHECK(static_cast<uint16_t>(o.port) == o.port);
  FUZZ_CHECK(o.domain >= -1 && o.domain <= 232);
  for (double hz : {o.tick_hz, o.fleet_hz}) {
    const Duration period = FromSeconds(1.0 / hz);
    FUZZ_CHECK(period > Duration::zero() && period < std::chrono::hours(24 * 365));
  }
  FUZZ_CHECK(std::isfinite(o.reference_area) && o.reference_area >= 0);
  FUZZ_CHECK(o.io_threads >= 1 && o.io_threads <= 64 && o.batch_window_ms >= 1);
  if (!o.map_extent.empty()) {
    const Result<mapping::MapExtent> extent = gcs::ParseMapExtent(o.map_extent);
    FUZZ_CHECK(extent.ok());
    FUZZ_CHECK(extent->max.x() > extent->min.x() && extent->max.y() > extent->min.y());
  }
  FUZZ_CHECK(o.max_map_cells == 0 || (o.max_map_cells >= 4096 && o.max_map_cells <= 1e9));
  FUZZ_CHECK(o.map3d_max_points == -1 ||
             static_cast<double>(static_cast<size_t>(o.map3d_max_points)) == o.map3d_max_points);
  for (const std::string& origin : o.allow_origins) {
    FUZZ_CHECK(origin.find('\0') == std::string::npos && origin.back() != '/');
  }
  for (const std::string* text : {&o.bind, &o.data_dir, &o.web_root}) {
    FUZZ_CHECK(std::strlen(text->c_str()) == text->size());
  }
  return 0;
}
