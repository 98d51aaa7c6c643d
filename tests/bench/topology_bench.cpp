// The topological map against the generated buildings' ground truth (issue 15
// §3 targets, docs/topology.md): per-room precision and recall as
// ipa_room_segmentation scores them (Bormann et al., ICRA 2016, §IV: each
// true room's overlap with its best-matching segment over the room's area,
// each segment's overlap with its best-matching true room over the segment's
// area), doors matched within 0.2 m (F1) with their width error, on the true
// maps and on partial maps (the free space within a geodesic reach of the
// start, the walls next to it; scored over the explored part); times of the
// final computation and of an update on the hospital map.
// --explore F1,F2,...: partial maps as a mission makes them (walls5): the
// shared map of an in-process exploration of --robots robots (MinPos,
// robot/exploration/exploration_sim.h: the LIDAR's geometry, frontiers left
// open, walls only where a beam ended) when it first knows each fraction of
// the reachable area, scored over its explored part the same way.
//
//   topology_bench [--seeds 20] [--first-seed 1] [--method distance|morphological|both]
//                  [--reach 0.5] [--resolution 0.03] [--wall-cells 5]
//                  [--door-width 0.9] [--corridor-width 2.4] [--check]
//                  [--map ros.yaml --picture out.png]
//                  [--explore 0.25,0.5,0.75,0.99 [--robots 5] [--explore-subsample 2]
//                   [--explore-cache DIR] [--door-errors DIR]]
//
// --explore-cache DIR: the exploration's maps are kept there (PNG of the wire
// bytes, one per seed and fraction) and read back on the next run, so two
// versions of the extractor are scored on the same maps without re-running
// the exploration. One exploration per seed gives all the fractions' maps
// (walls7; before, one run per fraction). --door-errors DIR: every missed and every false door of
// the --explore stages printed, with a picture of the map around it.
//
// --check: the smoke run's thresholds (mean precision and recall >= 0.90 on
// the true and the partial maps, doors F1 >= 0.95, width within 0.1 m and
// position within 0.2 m; the times are printed, not asserted).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "robot/exploration/exploration_sim.h"
#include "robot/sim/building_generator.h"
#include "shared/core/map_tiles.h"
#include "shared/io/ros_map.h"
#include "shared/mapping/topology.h"
#include "tests/bench/bench_data.h"

namespace cartomatic::bench {
namespace {

using mapping::SegmentationMethod;
using mapping::Topology;
using mapping::TopologyOptions;

struct Scores {
  std::vector<double> recall;     // Per true space.
  std::vector<double> precision;  // Per segment.
  int doors_true = 0;
  int doors_found = 0;
  int doors_matched = 0;
  int doors_ignored = 0;  // Found on a true door not counted yet: neither.
  double max_position_error = 0.0;
  double max_width_error = 0.0;
  double sum_width_error = 0.0;
  double max_final_ms = 0.0;
  double min_time = 1e18, max_time = 0.0, sum_time = 0.0;  // --explore: when (simulated s).
  std::vector<Eigen::Vector2d> missed;                     // True doors counted and not found.
  std::vector<Eigen::Vector2d> false_doors;                // Doors found on no true door.

  void Add(const Scores& s) {
    recall.insert(recall.end(), s.recall.begin(), s.recall.end());
    precision.insert(precision.end(), s.precision.begin(), s.precision.end());
    doors_true += s.doors_true;
    doors_found += s.doors_found;
    doors_matched += s.doors_matched;
    doors_ignored += s.doors_ignored;
    max_position_error = std::max(max_position_error, s.max_position_error);
    max_width_error = std::max(max_width_error, s.max_width_error);
    sum_width_error += s.sum_width_error;
    max_final_ms = std::max(max_final_ms, s.max_final_ms);
    min_time = std::min(min_time, s.min_time);
    max_time = std::max(max_time, s.max_time);
    sum_time += s.sum_time;
  }
  static double Mean(const std::vector<double>& v) {
    double sum = 0.0;
    for (double x : v) sum += x;
    return v.empty() ? 0.0 : sum / v.size();
  }
  double F1() const {
    const double p = doors_found ? double(doors_matched) / doors_found : 0.0;
    const double r = doors_true ? double(doors_matched) / doors_true : 1.0;
    return p + r > 0 ? 2 * p * r / (p + r) : 0.0;
  }
};

double Ms(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// This thread's CPU time (ms): on a machine shared by many builds the wall
// time says more about the neighbours than about the code.
double CpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

// Keeps the free cells within `reach` (fraction of all free cells, by
// breadth-first order from the start) and the walls 8-adjacent to them;
// everything else unknown.
Grid2D<uint8_t> Partial(const sim::Building& b, double reach) {
  const Grid2D<uint8_t>& g = b.occupancy;
  const int w = g.width();
  const int h = g.height();
  long free_cells = 0;
  for (uint8_t v : g.data()) free_cells += v == 0;
  const long keep = static_cast<long>(reach * free_cells);
  Grid2D<uint8_t> out(g.limits(), kUnknownCell);
  std::vector<uint8_t> seen(g.data().size(), 0);
  const CellIndex s = g.limits().WorldToCell(b.start);
  std::deque<int> queue{s.y() * w + s.x()};
  seen[queue.front()] = 1;
  long kept = 0;
  while (!queue.empty() && kept < keep) {
    const int k = queue.front();
    queue.pop_front();
    out.data()[k] = 0;
    ++kept;
    const int i = k % w, j = k / w;
    for (int dj = -1; dj <= 1; ++dj) {
      for (int di = -1; di <= 1; ++di) {
        const int ni = i + di, nj = j + dj;
        if (ni < 0 || nj < 0 || ni >= w || nj >= h) continue;
        const int n = nj * w + ni;
        if (g.data()[n] == 100) out.data()[n] = 100;
        if (seen[n] || g.data()[n] != 0 || (di != 0 && dj != 0)) continue;
        seen[n] = 1;
        queue.push_back(n);
      }
    }
  }
  return out;
}

// Scores a topology against the building, over the free cells of `map`.
Scores Score(const sim::Building& b, const Grid2D<uint8_t>& map, const Topology& t,
             double min_true_area) {
  const MapLimits& limits = map.limits();
  const double res = limits.resolution();
  std::vector<Eigen::AlignedBox2d> truth = b.rooms;
  truth.push_back(b.corridor);
  // Overlaps [true][segment] over the explored free cells.
  const int n_seg = static_cast<int>(t.spaces.size());
  std::vector<std::vector<long>> overlap(truth.size(), std::vector<long>(n_seg, 0));
  std::vector<long> true_cells(truth.size(), 0), seg_cells(n_seg, 0);
  for (int j = 0; j < limits.height(); ++j) {
    for (int i = 0; i < limits.width(); ++i) {
      if (map.at(i, j) != 0) continue;
      const Eigen::Vector2d p = limits.CellCenter(CellIndex(i, j));
      int g = -1;
      for (size_t k = 0; k < truth.size() && g < 0; ++k) {
        if (truth[k].contains(p)) g = static_cast<int>(k);
      }
      const int s = t.labels.at(i, j);
      if (g >= 0) ++true_cells[g];
      if (s >= 0) ++seg_cells[s];
      if (g >= 0 && s >= 0) ++overlap[g][s];
    }
  }
  Scores out;
  std::vector<bool> counted(truth.size(), false);
  for (size_t g = 0; g < truth.size(); ++g) {
    if (true_cells[g] * res * res < min_true_area) continue;
    counted[g] = true;
    long best = 0;
    for (int s = 0; s < n_seg; ++s) best = std::max(best, overlap[g][s]);
    out.recall.push_back(double(best) / true_cells[g]);
  }
  for (int s = 0; s < n_seg; ++s) {
    long best = 0;
    for (size_t g = 0; g < truth.size(); ++g) best = std::max(best, overlap[g][s]);
    out.precision.push_back(seg_cells[s] ? double(best) / seg_cells[s] : 0.0);
  }
  // Doors: the true ones whose room counts and whose opening is explored.
  std::vector<bool> used(t.doors.size(), false);
  std::vector<bool> matched(b.doors.size(), false);
  for (size_t d = 0; d < b.doors.size(); ++d) {
    if (!counted[d]) continue;
    const Eigen::Vector2d c = b.doors[d].center();
    if (map.at(limits.WorldToCell(c)) != 0) continue;
    ++out.doors_true;
    const Eigen::Vector2d size = b.doors[d].sizes();
    const double width = std::max(size.x(), size.y());
    int best = -1;
    for (size_t k = 0; k < t.doors.size(); ++k) {
      const double e = (t.doors[k].position - c).norm();
      if (!used[k] && e <= 0.2 && (best < 0 || e < (t.doors[best].position - c).norm())) {
        best = static_cast<int>(k);
      }
    }
    if (best < 0) continue;
    used[best] = true;
    matched[d] = true;
    ++out.doors_matched;
    const double we = std::abs(t.doors[best].width_m - width);
    out.max_position_error = std::max(out.max_position_error, (t.doors[best].position - c).norm());
    out.max_width_error = std::max(out.max_width_error, we);
    out.sum_width_error += we;
  }
  // A door found on a true door that is not counted yet (its room has under
  // min_true_area explored, or its opening's middle is not explored free) is
  // neither a match nor an error: the rule that leaves the true door out
  // leaves its detection out too (walls6; before, such a detection was
  // counted false).
  for (size_t k = 0; k < t.doors.size(); ++k) {
    if (used[k]) continue;
    for (size_t d = 0; d < b.doors.size() && !used[k]; ++d) {
      const Eigen::Vector2d c = b.doors[d].center();
      const bool counts = counted[d] && map.at(limits.WorldToCell(c)) == 0;
      if (!counts && (t.doors[k].position - c).norm() <= 0.2) {
        used[k] = true;
        ++out.doors_ignored;
      }
    }
  }
  out.doors_found = static_cast<int>(t.doors.size()) - out.doors_ignored;
  for (size_t d = 0; d < b.doors.size(); ++d) {
    if (!counted[d] || map.at(limits.WorldToCell(b.doors[d].center())) != 0) continue;
    if (!matched[d]) out.missed.push_back(b.doors[d].center());
  }
  for (size_t k = 0; k < t.doors.size(); ++k) {
    if (!used[k]) out.false_doors.push_back(t.doors[k].position);  // Ignored ones are used.
  }
  return out;
}

void Print(const char* what, const Scores& s) {
  std::printf(
      "%-30s recall %.3f (min %.3f, %zu rooms)  precision %.3f (min %.3f, %zu segments)  doors "
      "F1 %.3f (%d true, %d found, %d matched, %d on doors not counted yet)  position <= %.3f m  "
      "width mean %.3f max %.3f m  "
      "final <= %.0f ms CPU\n",
      what, Scores::Mean(s.recall),
      s.recall.empty() ? 0.0 : *std::min_element(s.recall.begin(), s.recall.end()), s.recall.size(),
      Scores::Mean(s.precision),
      s.precision.empty() ? 0.0 : *std::min_element(s.precision.begin(), s.precision.end()),
      s.precision.size(), s.F1(), s.doors_true, s.doors_found, s.doors_matched, s.doors_ignored,
      s.max_position_error, s.doors_matched ? s.sum_width_error / s.doors_matched : 0.0,
      s.max_width_error, s.max_final_ms);
}

bool Meets(const char* what, const Scores& s) {
  const bool ok = Scores::Mean(s.recall) >= 0.90 && Scores::Mean(s.precision) >= 0.90 &&
                  s.F1() >= 0.95 && s.max_position_error <= 0.2 && s.max_width_error <= 0.1;
  if (!ok) std::printf("FAIL: %s misses a target\n", what);
  return ok;
}

// Spaces in colours, walls black, unknown grey, doors as white discs.
void Picture(const Grid2D<uint8_t>& map, const Topology& t, const std::string& path) {
  const int w = map.width(), h = map.height();
  cv::Mat image(h, w, CV_8UC3);
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      cv::Vec3b c(200, 200, 200);
      const int s = t.labels.at(i, j);
      const uint8_t v = map.at(i, j);
      if (v != kUnknownCell && v >= 50) {
        c = cv::Vec3b(0, 0, 0);
      } else if (s >= 0) {
        const uint32_t hsh = uint32_t(s + 1) * 2654435761u;
        c = cv::Vec3b(80 + (hsh >> 8) % 170, 80 + (hsh >> 16) % 170, 80 + (hsh >> 24) % 170);
      } else if (v != kUnknownCell) {
        c = cv::Vec3b(255, 255, 255);
      }
      image.at<cv::Vec3b>(h - 1 - j, i) = c;
    }
  }
  const double res = map.limits().resolution();
  for (const mapping::Door& d : t.doors) {
    const Eigen::Vector2d q = (d.position - map.limits().origin()) / res;
    cv::circle(image, cv::Point(int(q.x()), h - 1 - int(q.y())), std::max(2, int(0.25 / res)),
               cv::Scalar(0, 0, 255), -1);
  }
  for (const mapping::Space& s : t.spaces) {
    const Eigen::Vector2d q = (s.centroid - map.limits().origin()) / res;
    cv::putText(image, s.kind == mapping::SpaceKind::kCorridor ? "C" : "R",
                cv::Point(int(q.x()) - 4, h - 1 - int(q.y()) + 4), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(0, 0, 0), 1);
  }
  cv::imwrite(path, image);
}

sim::Building MakeBuilding(int seed, double resolution, int wall_cells, double door_width,
                           double corridor_width) {
  sim::BuildingOptions bo;
  bo.seed = static_cast<uint64_t>(seed);
  bo.rooms = 6 + (seed * 7) % 25;  // 6..30, spread over the seeds.
  bo.resolution = resolution;
  bo.wall_cells = wall_cells;
  bo.door_width = door_width;
  bo.corridor_width = corridor_width;
  // Room widths 4..~8 m: the corridor grows with the rooms on a side.
  bo.length = std::max(40.0, (bo.rooms + 1) / 2 * 5.5);
  return sim::GenerateBuilding(bo);
}

// --door-errors: one line and one picture (8 x 8 m around it, drawn 3x: the
// spaces, the true doors' openings as yellow boxes, the doors found in red,
// the error ringed, green missed, blue false) per missed or false door, with
// the nearest true door and whether the score counts it (a false door near a
// true door that is not counted yet, or a missed one, tells the kind).
void ReportDoorErrors(const std::string& dir, int seed, double fraction, const sim::Building& b,
                      const Grid2D<uint8_t>& map, const Topology& t, const Scores& s,
                      double min_true_area) {
  const std::string stage =
      "seed" + std::to_string(seed) + "_" + std::to_string(static_cast<int>(fraction * 100 + 0.5));
  const std::string whole = dir + "/" + stage + ".png";
  Picture(map, t, whole);
  cv::Mat image = cv::imread(whole);
  const MapLimits& limits = map.limits();
  const double res = limits.resolution();
  auto pixel = [&](const Eigen::Vector2d& p) {
    const Eigen::Vector2d q = (p - limits.origin()) / res;
    return cv::Point(static_cast<int>(q.x()), image.rows - 1 - static_cast<int>(q.y()));
  };
  for (const Eigen::AlignedBox2d& d : b.doors) {
    cv::rectangle(image, pixel(d.min()), pixel(d.max()), cv::Scalar(0, 220, 255), 1);
  }
  // The explored free area of each true room (the score's rule for counting
  // its door).
  std::vector<double> explored(b.rooms.size(), 0.0);
  for (int j = 0; j < limits.height(); ++j) {
    for (int i = 0; i < limits.width(); ++i) {
      if (map.at(i, j) != 0) continue;
      const Eigen::Vector2d p = limits.CellCenter(CellIndex(i, j));
      for (size_t r = 0; r < b.rooms.size(); ++r) {
        if (b.rooms[r].contains(p)) explored[r] += res * res;
      }
    }
  }
  const int half = static_cast<int>(4.0 / res);
  auto one = [&](const Eigen::Vector2d& p, const char* kind, int n, const cv::Scalar& colour) {
    const cv::Point c = pixel(p);
    const cv::Rect box = cv::Rect(c.x - half, c.y - half, 2 * half, 2 * half) &
                         cv::Rect(0, 0, image.cols, image.rows);
    cv::Mat crop = image.clone();
    cv::circle(crop, c, static_cast<int>(0.5 / res), colour, 1);
    cv::Mat big;
    cv::resize(crop(box), big, cv::Size(), 3.0, 3.0, cv::INTER_NEAREST);
    const std::string path = dir + "/" + stage + "_" + kind + std::to_string(n) + ".png";
    cv::imwrite(path, big);
    size_t near = 0;
    for (size_t d = 1; d < b.doors.size(); ++d) {
      if ((b.doors[d].center() - p).norm() < (b.doors[near].center() - p).norm()) near = d;
    }
    const Eigen::Vector2d c_true = b.doors[near].center();
    std::printf(
        "door error: seed %d at %.0f %%: %s door at (%.2f, %.2f) -> %s; nearest true door %zu at "
        "(%.2f, %.2f), %.2f m off, its room %.1f m2 explored (counted from %.1f), its middle %s\n",
        seed, fraction * 100, kind, p.x(), p.y(), path.c_str(), near, c_true.x(), c_true.y(),
        (c_true - p).norm(), explored[near], min_true_area,
        map.at(limits.WorldToCell(c_true)) == 0 ? "free" : "not free");
  };
  for (size_t k = 0; k < s.missed.size(); ++k) one(s.missed[k], "missed", k, {0, 255, 0});
  for (size_t k = 0; k < s.false_doors.size(); ++k) {
    one(s.false_doors[k], "false", k, {255, 0, 0});
  }
}

std::string CachePath(const std::string& cache, int seed, int robots, double fraction) {
  return cache + "/explore_s" + std::to_string(seed) + "_r" + std::to_string(robots) + "_f" +
         std::to_string(static_cast<int>(fraction * 1000)) + ".png";
}

struct ExploredMap {
  Grid2D<uint8_t> map;
  double time = 0.0;  // Simulated s.
};

// The exploration's maps of `seed` at each of `fractions` (ascending): read
// from `cache` if they are all there, else one run that keeps the map at each
// fraction (the same maps as runs stopped there: exploration_sim.h
// MapSnapshot), written there when `cache` is set. The PNG holds the wire
// bytes; the limits are the scene's.
Result<std::vector<ExploredMap>> ExploredMaps(const exploration::ExplorationScene& scene, int seed,
                                              const std::vector<double>& fractions, int robots,
                                              const std::string& cache) {
  std::vector<ExploredMap> out;
  bool all_cached = !cache.empty();
  for (double f : fractions) {
    all_cached = all_cached && std::filesystem::exists(CachePath(cache, seed, robots, f));
  }
  if (all_cached) {
    for (double f : fractions) {
      const std::string path = CachePath(cache, seed, robots, f);
      const cv::Mat image = cv::imread(path, cv::IMREAD_UNCHANGED);
      Grid2D<uint8_t> map(scene.map_limits(), kUnknownCell);
      if (image.type() != CV_8U || image.rows != map.height() || image.cols != map.width()) {
        return FailedPreconditionError("--explore-cache: " + path +
                                       " is not an 8-bit map of this scene's size");
      }
      std::copy(image.data, image.data + image.total(), map.data().begin());
      double time = 0.0;
      std::ifstream time_file(path + ".time");  // The simulated s it was taken at.
      if (!(time_file >> time)) time = 0.0;
      out.push_back({std::move(map), time});
    }
    return out;
  }
  exploration::ExplorationSimOptions eo;
  eo.robots = robots;
  eo.seed = static_cast<uint64_t>(seed);
  eo.stop_coverage = fractions.back();
  eo.snapshot_coverage = fractions;
  Result<exploration::ExplorationSimResult> r = exploration::RunExplorationSim(scene, eo);
  if (!r.ok()) return r.status();
  for (size_t k = 0; k < fractions.size(); ++k) {
    exploration::MapSnapshot& m = r->snapshots[k];
    if (!cache.empty()) {
      const std::string path = CachePath(cache, seed, robots, fractions[k]);
      const cv::Mat image(m.map.height(), m.map.width(), CV_8U, m.map.data().data());
      std::ofstream time_file(path + ".time");
      time_file << m.time << "\n";
      if (!cv::imwrite(path, image) || !(time_file << std::flush)) {
        return InternalError("--explore-cache: cannot write " + path);
      }
    }
    out.push_back({std::move(m.map), m.time});
  }
  return out;
}

// --explore: per fraction, the scores of the exploration's map when it first
// knew that fraction of the reachable area (one run per seed, its map kept at
// each fraction: the same maps as runs stopped there, the run being
// deterministic).
Result<std::vector<Scores>> ExploredScores(int first_seed, int seeds, double resolution,
                                           int wall_cells, double door_width, double corridor_width,
                                           const std::vector<double>& fractions, int robots,
                                           int subsample, const std::string& cache,
                                           const std::string& errors, bool cached_only,
                                           const TopologyOptions& o, int* scored) {
  std::vector<Scores> out(fractions.size());
  *scored = 0;
  for (int seed = first_seed; seed < first_seed + seeds; ++seed) {
    if (cached_only) {
      bool all = true;
      for (double f : fractions)
        all = all && std::filesystem::exists(CachePath(cache, seed, robots, f));
      if (!all) {
        std::printf("seed %d: not all its maps are in %s, skipped\n", seed, cache.c_str());
        continue;
      }
    }
    ++*scored;
    const sim::Building b = MakeBuilding(seed, resolution, wall_cells, door_width, corridor_width);
    exploration::ExplorationSceneOptions so;
    so.start = b.start;
    so.map_subsample = subsample;
    Result<exploration::ExplorationScene> scene =
        exploration::ExplorationScene::Create(b.occupancy, so);
    if (!scene.ok()) return scene.status().WithContext("seed " + std::to_string(seed));
    const Result<std::vector<ExploredMap>> maps =
        ExploredMaps(*scene, seed, fractions, robots, cache);
    if (!maps.ok()) return maps.status().WithContext("seed " + std::to_string(seed));
    for (size_t k = 0; k < fractions.size(); ++k) {
      const Grid2D<uint8_t>& map = (*maps)[k].map;
      const Result<Topology> t = mapping::ComputeTopology(map, o);
      if (!t.ok()) return t.status().WithContext("seed " + std::to_string(seed));
      Scores s = Score(b, map, *t, o.min_space_area + 0.5);
      s.min_time = s.max_time = s.sum_time = (*maps)[k].time;
      if (!errors.empty()) {
        ReportDoorErrors(errors, seed, fractions[k], b, map, *t, s, o.min_space_area + 0.5);
      }
      out[k].Add(s);
    }
  }
  return out;
}

int Run(int argc, char** argv) {
  CLI::App app{"topology_bench: rooms and doors against the generated buildings' truth"};
  int seeds = 20;
  int first_seed = 1;
  std::string explore_cache, door_errors;
  bool legacy_doors = false, cached_only = false, no_chord_near = false;
  std::string method_name = "both";
  double reach = 0.5;
  bool check = false;
  std::string map_yaml, picture;
  std::vector<double> explore;
  int robots = 5;
  int explore_subsample = 2;
  double resolution = 0.03;
  int wall_cells = 5;
  double door_width = 0.9, corridor_width = 2.4;
  app.add_option("--seeds", seeds, "buildings (rooms 6..30 over the seeds)")
      ->check(CLI::Range(1, 1000));
  app.add_option("--first-seed", first_seed, "first building's seed (the CTest run uses 1..6)")
      ->check(CLI::Range(1, 100000));
  app.add_option("--method", method_name, "distance, morphological or both");
  app.add_option("--reach", reach, "partial maps: fraction of the free space explored")
      ->check(CLI::Range(0.05, 1.0));
  app.add_option("--resolution", resolution, "the buildings' cell size (m)")
      ->check(CLI::Range(0.01, 0.1));
  app.add_option("--wall-cells", wall_cells, "the buildings' wall thickness (cells)")
      ->check(CLI::Range(1, 10));
  app.add_option("--door-width", door_width, "the buildings' doors (m)")
      ->check(CLI::Range(0.6, 1.6));
  app.add_option("--corridor-width", corridor_width, "the buildings' corridor (m)")
      ->check(CLI::Range(1.2, 4.0));
  app.add_flag("--check", check, "fail unless the targets are met (the CTest smoke run)");
  app.add_option("--map", map_yaml, "also segment this ROS map (YAML) ...");
  app.add_option("--picture", picture, "... and draw it here (PNG)");
  app.add_option("--explore", explore,
                 "partial maps of an exploration run at these fractions of the reachable area")
      ->delimiter(',')
      ->check(CLI::Range(0.05, 1.0));
  app.add_option("--robots", robots, "robots of the --explore runs")->check(CLI::Range(1, 64));
  app.add_option("--explore-subsample", explore_subsample,
                 "--explore map cell = this many building cells (2: 6 cm, the paper's)")
      ->check(CLI::Range(1, 4));
  app.add_option("--explore-cache", explore_cache,
                 "--explore maps kept in (and read back from) this folder");
  app.add_option("--door-errors", door_errors,
                 "--explore: print every missed and false door, pictures in this folder");
  app.add_flag("--legacy-doors", legacy_doors,
               "doors from the spaces' boundary only (door_from_jambs off: the figures before "
               "walls6)");
  app.add_flag("--no-chord-near-boundary", no_chord_near,
               "a door no jamb chord crosses keeps the boundary's estimate (door_chord_near_"
               "boundary off: the figures before walls7)");
  app.add_flag("--explore-cached-only", cached_only,
               "--explore: score only the seeds whose maps are all in --explore-cache");
  CLI11_PARSE(app, argc, argv);
  if (!std::is_sorted(explore.begin(), explore.end()) ||
      std::adjacent_find(explore.begin(), explore.end()) != explore.end()) {
    std::fprintf(stderr, "--explore: the fractions must be ascending\n");
    return 2;
  }
  if (cached_only && explore_cache.empty()) {
    std::fprintf(stderr, "--explore-cached-only needs --explore-cache DIR\n");
    return 2;
  }
  std::vector<SegmentationMethod> methods;
  if (method_name == "distance" || method_name == "both") {
    methods.push_back(SegmentationMethod::kDistance);
  }
  if (method_name == "morphological" || method_name == "both") {
    methods.push_back(SegmentationMethod::kMorphological);
  }
  if (methods.empty()) {
    std::fprintf(stderr, "--method: '%s' is not distance, morphological or both\n",
                 method_name.c_str());
    return 2;
  }

  bool ok = true;
  for (SegmentationMethod method : methods) {
    TopologyOptions o;
    o.method = method;
    o.door_from_jambs = !legacy_doors;
    o.door_chord_near_boundary = !no_chord_near;
    Scores full, partial;
    for (int seed = first_seed; seed < first_seed + seeds; ++seed) {
      const sim::Building b =
          MakeBuilding(seed, resolution, wall_cells, door_width, corridor_width);
      for (int pass = 0; pass < 2; ++pass) {
        const Grid2D<uint8_t> map = pass == 0 ? b.occupancy : Partial(b, reach);
        const double c0 = CpuMs();
        const Result<Topology> t = mapping::ComputeTopology(map, o);
        const double ms = CpuMs() - c0;
        if (!t.ok()) {
          std::fprintf(stderr, "seed %d: %s\n", seed, t.status().ToString().c_str());
          return 1;
        }
        Scores s = Score(b, map, *t, o.min_space_area + 0.5);
        s.max_final_ms = ms;
        (pass == 0 ? full : partial).Add(s);
      }
    }
    const std::string name = mapping::SegmentationMethodName(method);
    if (!explore.empty()) {
      int scored = 0;
      Result<std::vector<Scores>> e = ExploredScores(
          first_seed, seeds, resolution, wall_cells, door_width, corridor_width, explore, robots,
          explore_subsample, explore_cache, door_errors, cached_only, o, &scored);
      if (!e.ok()) {
        std::fprintf(stderr, "--explore: %s\n", e.status().ToString().c_str());
        return 1;
      }
      for (size_t k = 0; k < explore.size(); ++k) {
        const std::string what =
            name + ", explored " + std::to_string(static_cast<int>(explore[k] * 100 + 0.5)) + " %";
        Print(what.c_str(), (*e)[k]);
        std::printf("%-30s at %.0f..%.0f simulated s (mean %.0f) of %d robots\n", "",
                    (*e)[k].min_time, (*e)[k].max_time, (*e)[k].sum_time / std::max(1, scored),
                    robots);
        std::printf("%-30s %d buildings\n", "", scored);
      }
    }
    Print((name + ", true maps").c_str(), full);
    Print((name + ", partial maps").c_str(), partial);
    if (method == SegmentationMethod::kDistance) {
      ok = Meets("true maps", full) && ok;
      ok = Meets("partial maps", partial) && ok;
    }

    // The hospital map: final and update times.
    const std::optional<std::string> yaml = DataFile("maps/hospital_section.yaml");
    if (!yaml) {
      std::printf("%s\n", kMissingData);
      if (check) return 77;
      continue;
    }
    const Result<io::LoadedMap> hospital = io::LoadRosMap(*yaml);
    if (!hospital.ok()) {
      std::fprintf(stderr, "%s\n", hospital.status().ToString().c_str());
      return 1;
    }
    double final_ms = 1e9, update_ms = 1e9, final_cpu = 1e9, update_cpu = 1e9;
    Result<Topology> t = mapping::ComputeTopology(hospital->occupancy, o);
    for (int rep = 0; rep < 5; ++rep) {
      auto t0 = std::chrono::steady_clock::now();
      double c0 = CpuMs();
      t = mapping::ComputeTopology(hospital->occupancy, o);
      final_cpu = std::min(final_cpu, CpuMs() - c0);
      final_ms = std::min(final_ms, Ms(t0));
      // An update: a 1 m² patch of new obstacles (a scan's worth of change).
      Grid2D<uint8_t> changed = hospital->occupancy;
      for (int j = 200; j < 225; ++j) {
        for (int i = 500 + rep; i < 525 + rep; ++i) {
          if (changed.at(i, j) == 0) changed.at(i, j) = (i + j) % 7 == 0 ? 100 : 0;
        }
      }
      t0 = std::chrono::steady_clock::now();
      c0 = CpuMs();
      const Result<Topology> u = mapping::UpdateTopology(*t, changed, o);
      update_cpu = std::min(update_cpu, CpuMs() - c0);
      update_ms = std::min(update_ms, Ms(t0));
      if (!u.ok()) return 1;
    }
    std::printf(
        "%-30s hospital %dx%d: final %.1f ms CPU (%.1f wall), update %.1f ms CPU (%.1f wall), "
        "%zu spaces, %zu doors\n",
        name.c_str(), hospital->occupancy.width(), hospital->occupancy.height(), final_cpu,
        final_ms, update_cpu, update_ms, t->spaces.size(), t->doors.size());
    if (method == SegmentationMethod::kDistance) {
      // Speed is a benchmark figure, not a pass/fail of the smoke run (which
      // shares a loaded machine): a missed target is printed for the record.
      if (final_cpu > 1000.0 || update_cpu > 100.0 || full.max_final_ms > 1000.0) {
        std::printf("NOTE: a time target is missed (final <= 1000 ms, update <= 100 ms CPU)\n");
      }
      if (!picture.empty() && map_yaml.empty()) Picture(hospital->occupancy, *t, picture);
    }
  }
  if (!map_yaml.empty()) {
    const Result<io::LoadedMap> m = io::LoadRosMap(map_yaml);
    if (!m.ok()) {
      std::fprintf(stderr, "%s\n", m.status().ToString().c_str());
      return 1;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const Result<Topology> t = mapping::ComputeTopology(m->occupancy);
    if (!t.ok()) return 1;
    std::printf("%s: %zu spaces, %zu doors in %.1f ms\n", map_yaml.c_str(), t->spaces.size(),
                t->doors.size(), Ms(t0));
    if (!picture.empty()) Picture(m->occupancy, *t, picture);
  }
  if (check) std::printf(ok ? "check passed\n" : "check FAILED\n");
  return check && !ok ? 1 : 0;
}

}  // namespace
}  // namespace cartomatic::bench

int main(int argc, char** argv) { return cartomatic::bench::Run(argc, argv); }
