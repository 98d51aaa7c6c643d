// `gcs_store_bench [--keyframes N] [--tiles N] [--batch-window-ms W] [--json]`:
// what the SQLite mission store sustains on this machine.
//  1. Keyframe ingest: N keyframes of 1081 beams (Hokuyo UTM-30LX) through
//     AppendKeyframe, then Flush; keyframes/s from the first append to the end
//     of the flush, and the cost of one append on the calling (DDS) thread.
//  2. Tile ingest: the same for versions of 64 x 64 tiles (a building's map
//     of 400 tiles changing round robin), then the reads of a download and of
//     a resuming client: LatestTiles, LatestTiles(until), TilesSince.
//  3. Loss window: rows appended at a steady rate; the lag from each append to
//     the commit that includes it is what a crash can lose (durability
//     contract, mission_store.h), set by the batch window.
// Each phase writes a fresh database in a temporary folder, removed at the
// end; its size is taken after the store is closed (WAL checkpointed).
// Every phase then reads back what it wrote (the reads are timed too): every
// keyframe equal to the one appended, each tile's latest version (also as of
// half the ingest, and the last 100 versions) equal to the one appended last.
// A row missing or different fails the run (exit 1), naming it: the CTest
// smoke run checks that every row written is read back.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

#include "gcs_server/storage/mission_store.h"

namespace cartomatic::gcs {
namespace {

using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }
double Micros(Clock::duration d) { return std::chrono::duration<double, std::micro>(d).count(); }

// A scan of a room: smooth walls at 1-12 m with ~1 cm noise and 3 % invalid
// returns, so that zlib sees what a real scan gives it (ranges compress little).
KeyframeRow MakeKeyframe(int64_t mission, int robot, uint32_t seq, std::mt19937& rng) {
  KeyframeRow k;
  k.mission = mission;
  k.robot = robot;
  k.seq = seq;
  k.t = 0.1 * seq;
  k.pose = Pose2(0.01 * seq, 0.002 * seq, 0.001 * seq);
  k.angle_min = -0.75 * std::numbers::pi;
  k.angle_increment = 1.5 * std::numbers::pi / 1080;
  k.range_min = 0.1f;
  k.range_max = 30.0f;
  k.ranges_mm.resize(1081);
  std::normal_distribution<double> noise(0.0, 10.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double phase = 0.01 * seq;
  for (size_t i = 0; i < k.ranges_mm.size(); ++i) {
    const double wall = 6500.0 + 5500.0 * std::sin(i / 90.0 + phase);
    k.ranges_mm[i] =
        u(rng) < 0.03 ? 0 : static_cast<uint16_t>(std::clamp(wall + noise(rng), 100.0, 30000.0));
  }
  return k;
}

// The global map of a 100 m x 64 m building: 25 x 16 tiles of 3.2 m.
constexpr int kMapTilesX = 25;
constexpr int kMapTiles = kMapTilesX * 16;

// Version `index + 1` of the map (one tile changes per version, round robin
// over the map): free space, a wall, unknown beyond.
TileRow MakeTile(int64_t mission, int index, std::mt19937& rng) {
  TileRow t;
  t.mission = mission;
  t.layer = "global";
  t.tx = (index % kMapTiles) % kMapTilesX;
  t.ty = (index % kMapTiles) / kMapTilesX;
  t.version = static_cast<uint64_t>(index) + 1;
  t.t = 0.01 * index;
  std::uniform_int_distribution<int> pick(0, kTileSize - 1);
  const int known_rows = pick(rng);
  const int wall_col = pick(rng);
  for (int y = 0; y < kTileSize; ++y) {
    for (int x = 0; x < kTileSize; ++x) {
      uint8_t v = kUnknownCell;
      if (y <= known_rows)
        v = (x == wall_col || y == known_rows) ? 100 : (rng() % 16 == 0 ? 20 : 0);
      t.cells[y * kTileSize + x] = v;
    }
  }
  return t;
}

// What differs between a row read back and the one appended ("" = nothing).
// Pose2 normalises the angle on construction, which may move its last bit.
std::string Difference(const KeyframeRow& read, const KeyframeRow& written) {
  if (read.mission != written.mission) return "mission";
  if (read.t != written.t) return "t";
  if (read.pose.x() != written.pose.x() || read.pose.y() != written.pose.y() ||
      std::abs(read.pose.theta() - written.pose.theta()) > 1e-15) {
    return "pose";
  }
  if (read.angle_min != written.angle_min || read.angle_increment != written.angle_increment ||
      read.range_min != written.range_min || read.range_max != written.range_max) {
    return "scan geometry";
  }
  if (read.ranges_mm != written.ranges_mm) return "ranges";
  return "";
}

std::string Difference(const TileRow& read, const TileRow& written) {
  if (read.mission != written.mission || read.layer != written.layer ||
      read.level != written.level) {
    return "mission, layer or level";
  }
  if (read.version != written.version) {
    return "version " + std::to_string(read.version) + " instead of " +
           std::to_string(written.version);
  }
  if (read.t != written.t || read.resolution != written.resolution) return "t or resolution";
  if (read.cells != written.cells) return "cells";
  return "";
}

// Checks `read` against `written` (keyed by (robot, seq)); appends what is
// wrong to `problems`, at most a few rows by name.
void CheckKeyframes(const char* phase, const std::vector<KeyframeRow>& read,
                    const std::vector<KeyframeRow>& written, std::vector<std::string>& problems) {
  std::map<std::pair<int, uint32_t>, const KeyframeRow*> expected;
  for (const KeyframeRow& k : written) expected[{k.robot, k.seq}] = &k;
  size_t matched = 0, named = 0;
  for (const KeyframeRow& k : read) {
    const auto it = expected.find({k.robot, k.seq});
    const std::string diff =
        it == expected.end() ? "not written, or read twice" : Difference(k, *it->second);
    if (diff.empty()) {
      ++matched;
      expected.erase(it);
    } else if (named++ < 3) {
      problems.push_back(std::string(phase) + ": keyframe (robot " + std::to_string(k.robot) +
                         ", seq " + std::to_string(k.seq) + ") read back differs: " + diff);
    }
  }
  if (matched != written.size() || read.size() != written.size()) {
    problems.push_back(std::string(phase) + ": " + std::to_string(matched) + " of " +
                       std::to_string(written.size()) + " keyframes written read back equal (" +
                       std::to_string(read.size()) + " read)");
  }
}

// Checks a tile query against the versions it must return, keyed by (tx, ty).
void CheckTiles(const std::string& query, const std::vector<TileRow>& read,
                const std::map<std::pair<int, int>, TileRow>& expected,
                std::vector<std::string>& problems) {
  size_t matched = 0, named = 0;
  for (const TileRow& t : read) {
    const auto it = expected.find({t.tx, t.ty});
    const std::string diff = it == expected.end() ? "not expected" : Difference(t, it->second);
    if (diff.empty()) {
      ++matched;
    } else if (named++ < 3) {
      problems.push_back(query + ": tile (" + std::to_string(t.tx) + ", " + std::to_string(t.ty) +
                         ") read back differs: " + diff);
    }
  }
  if (matched != expected.size() || read.size() != expected.size()) {
    problems.push_back(query + ": " + std::to_string(matched) + " of " +
                       std::to_string(expected.size()) + " tiles read back equal (" +
                       std::to_string(read.size()) + " read)");
  }
}

uint64_t FileBytes(const std::string& path) {
  std::error_code ec;
  uint64_t total = 0;
  for (const char* suffix : {"", "-wal"}) {
    const auto size = fs::file_size(path + suffix, ec);
    if (!ec) total += size;
  }
  return total;
}

struct IngestResult {
  int64_t rows = 0;
  double seconds = 0.0;  // First append to the end of Flush.
  double append_us_mean = 0.0;
  double append_us_max = 0.0;
  uint64_t failed = 0;
  uint64_t batches = 0;
  uint64_t db_bytes = 0;
  double RowsPerSecond() const { return seconds > 0 ? rows / seconds : 0.0; }
};

// Appends every row (moved out of `rows`), then flushes, timing both.
template <typename Row, typename AppendFn>
IngestResult Ingest(MissionStore& store, std::vector<Row>& rows, AppendFn&& append) {
  IngestResult r;
  r.rows = static_cast<int64_t>(rows.size());
  const auto start = Clock::now();
  double max_us = 0.0;
  for (Row& row : rows) {
    const auto before = Clock::now();
    append(std::move(row));
    max_us = std::max(max_us, Micros(Clock::now() - before));
  }
  const auto appended = Clock::now();
  const Status flushed = store.Flush();
  r.seconds = Seconds(Clock::now() - start);
  r.append_us_mean = rows.empty() ? 0.0 : Micros(appended - start) / rows.size();
  r.append_us_max = max_us;
  const StoreStats stats = store.stats();
  r.failed = stats.failed;
  r.batches = stats.batches;
  if (!flushed.ok()) std::fprintf(stderr, "gcs_store_bench: %s\n", flushed.ToString().c_str());
  return r;
}

struct LagResult {
  int64_t rows = 0;
  double rate = 0.0;  // Rows/s offered.
  double lag_ms_mean = 0.0;
  double lag_ms_max = 0.0;
  int64_t uncommitted = 0;  // Rows not committed a minute after the last append.
};

// Appends keyframes at `rate` per second for `seconds`, while a sampler
// records when the committed count passes each row (rows commit in order).
// `written` receives a copy of every row appended.
LagResult MeasureLag(MissionStore& store, int64_t mission, double rate, double seconds,
                     std::vector<KeyframeRow>& written) {
  const uint64_t base = store.stats().committed;
  const int64_t n = std::max<int64_t>(1, std::llround(rate * seconds));
  std::vector<Clock::time_point> appended(n);
  std::vector<Clock::time_point> committed(n);
  std::atomic<bool> done{false};
  int64_t seen = 0;  // Rows seen committed; all of them unless some failed.
  std::thread sampler([&] {
    auto give_up = Clock::time_point::max();
    while (seen < n) {
      const int64_t count = static_cast<int64_t>(store.stats().committed - base);
      const auto now = Clock::now();
      for (; seen < std::min(count, n); ++seen) committed[seen] = now;
      if (done && give_up == Clock::time_point::max()) give_up = now + std::chrono::seconds(60);
      if (now > give_up) break;
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
  });
  std::mt19937 rng(3);
  const auto start = Clock::now();
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate));
  for (int64_t i = 0; i < n; ++i) {
    std::this_thread::sleep_until(start + i * period);
    KeyframeRow k =
        MakeKeyframe(mission, 1 + static_cast<int>(i % 3), static_cast<uint32_t>(i), rng);
    written.push_back(k);
    appended[i] = Clock::now();
    store.AppendKeyframe(std::move(k));
  }
  // No Flush: the lag is what the writer does on its own.
  done = true;
  sampler.join();
  LagResult r;
  r.rows = n;
  r.rate = rate;
  r.uncommitted = n - seen;
  double sum = 0.0;
  for (int64_t i = 0; i < seen; ++i) {
    const double ms = std::chrono::duration<double, std::milli>(committed[i] - appended[i]).count();
    sum += ms;
    r.lag_ms_max = std::max(r.lag_ms_max, ms);
  }
  r.lag_ms_mean = seen > 0 ? sum / seen : 0.0;
  return r;
}

nlohmann::json ToJson(const IngestResult& r, const char* unit) {
  return {{"rows", r.rows},
          {std::string(unit) + "_per_s", r.RowsPerSecond()},
          {"seconds", r.seconds},
          {"append_us_mean", r.append_us_mean},
          {"append_us_max", r.append_us_max},
          {"batches", r.batches},
          {"failed", r.failed},
          {"db_bytes_per_row", r.rows ? static_cast<double>(r.db_bytes) / r.rows : 0.0}};
}

int Run(int argc, char** argv) {
  int keyframes = 20000;
  int tiles = -1;
  int batch_window_ms = 200;
  double lag_rate = 400.0;
  double lag_seconds = 2.0;
  std::string folder;
  bool json = false;
  bool keep = false;
  CLI::App app("Ingest rate and loss window of the SQLite mission store");
  app.add_option("--keyframes", keyframes, "Keyframes of 1081 beams to ingest")
      ->check(CLI::PositiveNumber);
  app.add_option("--tiles", tiles, "Tiles to ingest (default: as many as keyframes)");
  app.add_option("--batch-window-ms", batch_window_ms, "SqliteStoreOptions::batch_window")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--lag-rate", lag_rate, "Rows/s offered while measuring the loss window")
      ->check(CLI::PositiveNumber);
  app.add_option("--lag-seconds", lag_seconds, "Duration of the loss-window phase")
      ->check(CLI::PositiveNumber);
  app.add_option("--dir", folder, "Folder for the temporary databases (default: $TMPDIR)");
  app.add_flag("--json", json, "Print one JSON object");
  app.add_flag("--keep", keep, "Keep the databases (the folder is printed on stderr)");
  CLI11_PARSE(app, argc, argv);
  if (tiles < 0) tiles = keyframes;

  const fs::path base = folder.empty() ? fs::temp_directory_path() : fs::path(folder);
  const fs::path work = base / ("gcs_store_bench_" + std::to_string(::getpid()));
  std::error_code ec;
  fs::create_directories(work, ec);
  if (ec) {
    std::fprintf(stderr, "gcs_store_bench: %s: %s\n", work.c_str(), ec.message().c_str());
    return 1;
  }
  struct Cleanup {
    fs::path path;
    bool keep;
    ~Cleanup() {
      std::error_code ignored;
      if (keep) {
        std::fprintf(stderr, "gcs_store_bench: databases kept in %s\n", path.c_str());
      } else {
        fs::remove_all(path, ignored);
      }
    }
  } cleanup{work, keep};

  SqliteStoreOptions options;
  options.batch_window = std::chrono::milliseconds(batch_window_ms);
  auto open = [&](const char* name) -> std::unique_ptr<MissionStore> {
    auto store = OpenSqliteMissionStore((work / name).string(), options);
    if (!store.ok()) {
      std::fprintf(stderr, "gcs_store_bench: %s\n", store.status().ToString().c_str());
      return nullptr;
    }
    return std::move(store).value();
  };
  std::mt19937 rng(1);

  std::vector<std::string> problems;  // Rows lost or read back different: the run fails.
  struct Read {
    const char* name;
    const char* unit;  // "keyframes" or "tiles".
    size_t rows = 0;
    double ms = 0.0;
  };
  std::vector<Read> reads;
  // Runs a timed read; nullopt (and a problem) when it fails.
  auto time_read = [&](const char* name, const char* unit,
                       auto&& query) -> std::optional<std::decay_t<decltype(*query())>> {
    const auto start = Clock::now();
    auto result = query();
    const double ms = Seconds(Clock::now() - start) * 1e3;
    if (!result.ok()) {
      problems.push_back(std::string(name) + ": " + result.status().ToString());
      return std::nullopt;
    }
    reads.push_back(Read{name, unit, result->size(), ms});
    return std::move(result).value();
  };
  auto check_committed = [&](const char* phase, const IngestResult& r) {
    if (r.failed > 0) {
      problems.push_back(std::string(phase) + ": " + std::to_string(r.failed) + " of " +
                         std::to_string(r.rows) + " rows failed to commit");
    }
  };

  IngestResult keyframe_result;
  size_t keyframes_verified = 0;
  {
    const std::string path = (work / "keyframes.db").string();
    auto store = open("keyframes.db");
    if (!store) return 1;
    auto mission = store->CreateMission(MissionRow{});
    if (!mission.ok()) return 1;
    std::vector<KeyframeRow> rows;
    rows.reserve(keyframes);
    for (int i = 0; i < keyframes; ++i) {
      rows.push_back(MakeKeyframe(*mission, 1 + i % 3, static_cast<uint32_t>(i / 3), rng));
    }
    const std::vector<KeyframeRow> written = rows;  // Ingest moves the rows out.
    keyframe_result =
        Ingest(*store, rows, [&](KeyframeRow&& k) { store->AppendKeyframe(std::move(k)); });
    check_committed("keyframes", keyframe_result);
    // A mission's keyframes as a download reads them (gcs_map_bench, exports).
    if (auto read =
            time_read("keyframes", "keyframes", [&] { return store->Keyframes(*mission); })) {
      CheckKeyframes("keyframes", *read, written, problems);
      keyframes_verified += written.size();
    }
    store.reset();
    keyframe_result.db_bytes = FileBytes(path);
  }

  IngestResult tile_result;
  size_t tiles_verified = 0;
  {
    const std::string path = (work / "tiles.db").string();
    auto store = open("tiles.db");
    if (!store) return 1;
    auto mission = store->CreateMission(MissionRow{});
    if (!mission.ok()) return 1;
    std::vector<TileRow> rows;
    rows.reserve(tiles);
    // What each read must return, keyed by (tx, ty): the latest version of
    // every tile, and the latest as of half the ingest (version tiles / 2 + 1).
    const double until_half = 0.01 * (tiles / 2);
    std::map<std::pair<int, int>, TileRow> latest, latest_until_half;
    for (int i = 0; i < tiles; ++i) {
      rows.push_back(MakeTile(*mission, i, rng));
      latest[{rows.back().tx, rows.back().ty}] = rows.back();
      if (i <= tiles / 2) latest_until_half[{rows.back().tx, rows.back().ty}] = rows.back();
    }
    tile_result = Ingest(*store, rows, [&](TileRow&& t) { store->AppendTile(std::move(t)); });
    check_committed("tiles", tile_result);
    if (auto read = time_read("latest_tiles", "tiles",
                              [&] { return store->LatestTiles(*mission, "global"); })) {
      CheckTiles("latest_tiles", *read, latest, problems);
      tiles_verified += latest.size();
    }
    if (auto read = time_read("latest_tiles_until_half", "tiles",
                              [&] { return store->LatestTiles(*mission, "global", until_half); })) {
      CheckTiles("latest_tiles_until_half", *read, latest_until_half, problems);
      tiles_verified += latest_until_half.size();
    }
    // A client that saw all but the last 100 versions.
    const uint64_t since = tiles > 100 ? static_cast<uint64_t>(tiles - 100) : 0;
    std::map<std::pair<int, int>, TileRow> newer;
    for (const auto& [key, t] : latest) {
      if (t.version > since) newer.emplace(key, t);
    }
    if (auto read = time_read("tiles_since_last_100", "tiles",
                              [&] { return store->TilesSince(*mission, "global", since); })) {
      CheckTiles("tiles_since_last_100", *read, newer, problems);
      tiles_verified += newer.size();
    }
    store.reset();
    tile_result.db_bytes = FileBytes(path);
  }

  LagResult lag;
  {
    auto store = open("lag.db");
    if (!store) return 1;
    auto mission = store->CreateMission(MissionRow{});
    if (!mission.ok()) return 1;
    std::vector<KeyframeRow> written;
    lag = MeasureLag(*store, *mission, lag_rate, lag_seconds, written);
    if (lag.uncommitted > 0) {
      problems.push_back("loss window: " + std::to_string(lag.uncommitted) + " of " +
                         std::to_string(lag.rows) + " keyframes not committed a minute later");
    }
    if (Status flushed = store->Flush(); !flushed.ok()) {
      problems.push_back("loss window: " + flushed.ToString());
    }
    Result<std::vector<KeyframeRow>> read = store->Keyframes(*mission);
    if (!read.ok()) {
      problems.push_back("loss window: " + read.status().ToString());
    } else {
      CheckKeyframes("loss window", *read, written, problems);
      keyframes_verified += written.size();
    }
  }

  if (json) {
    nlohmann::json out = {
        {"beams", 1081},
        {"batch_window_ms", batch_window_ms},
        {"max_batch_rows", options.max_batch_rows},
        {"keyframes", ToJson(keyframe_result, "keyframes")},
        {"tiles", ToJson(tile_result, "tiles")},
        {"loss_window",
         {{"batch_window_ms", batch_window_ms},
          {"rows", lag.rows},
          {"rate_rows_per_s", lag.rate},
          {"lag_ms_mean", lag.lag_ms_mean},
          {"lag_ms_max", lag.lag_ms_max}}},
    };
    for (const Read& r : reads) out["reads"][r.name] = {{r.unit, r.rows}, {"ms", r.ms}};
    out["read_back"] = {{"keyframes_equal", keyframes_verified},
                        {"tiles_equal", tiles_verified},
                        {"ok", problems.empty()},
                        {"problems", problems}};
    std::printf("%s\n", out.dump(2).c_str());
  } else {
    std::printf(
        "keyframes: %lld x 1081 beams in %.3f s = %.0f keyframes/s (append %.2f us mean, "
        "%.0f us max; %llu batches; %.0f bytes/keyframe on disk)\n",
        static_cast<long long>(keyframe_result.rows), keyframe_result.seconds,
        keyframe_result.RowsPerSecond(), keyframe_result.append_us_mean,
        keyframe_result.append_us_max, static_cast<unsigned long long>(keyframe_result.batches),
        keyframe_result.rows ? static_cast<double>(keyframe_result.db_bytes) / keyframe_result.rows
                             : 0.0);
    std::printf(
        "tiles: %lld versions of 64x64 tiles in %.3f s = %.0f tiles/s (append %.2f us mean, %.0f "
        "us max; %llu "
        "batches; %.0f bytes/tile on disk)\n",
        static_cast<long long>(tile_result.rows), tile_result.seconds, tile_result.RowsPerSecond(),
        tile_result.append_us_mean, tile_result.append_us_max,
        static_cast<unsigned long long>(tile_result.batches),
        tile_result.rows ? static_cast<double>(tile_result.db_bytes) / tile_result.rows : 0.0);
    for (const Read& r : reads) {
      std::printf("%s: %zu %s in %.1f ms\n", r.name, r.rows, r.unit, r.ms);
    }
    std::printf(
        "loss window: batch_window %d ms; %lld keyframes at %.0f/s: append-to-commit lag %.1f ms "
        "mean, %.1f ms max\n",
        batch_window_ms, static_cast<long long>(lag.rows), lag.rate, lag.lag_ms_mean,
        lag.lag_ms_max);
    if (problems.empty()) {
      std::printf("read back: every row as written (%zu keyframes, %zu tile versions)\n",
                  keyframes_verified, tiles_verified);
    }
  }
  for (const std::string& p : problems) {
    std::fprintf(stderr, "gcs_store_bench: FAILED: %s\n", p.c_str());
  }
  return problems.empty() ? 0 : 1;
}

}  // namespace
}  // namespace cartomatic::gcs

int main(int argc, char** argv) { return cartomatic::gcs::Run(argc, argv); }
