# Every benchmark of the project lives here (docs/architecture.md "Build").
# Each is also a CTest smoke run labelled `bench` (`ctest -L bench`) so CI
# builds and runs them; run the binaries from bin/ directly for real figures
# (docs/benchmarks.md). Their test support stays beside the code it drives:
# robot/node/testing (the in-process fleet), gcs_server/http/testing (the fake
# backend). Targets under tests/ are exempt from the include side rules
# (cartomatic_check_includes): a benchmark may wire both sides together.

# cartomatic_bench_test(NAME <test> COMMAND <exe> <args>... [TIMEOUT <s>]): a smoke
# run; exit 77 = skipped (the reference data is missing).
function(cartomatic_bench_test)
  if(NOT BUILD_TESTING)
    return()
  endif()
  cmake_parse_arguments(ARG "" "NAME;TIMEOUT" "COMMAND" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  add_test(NAME ${ARG_NAME} COMMAND ${ARG_COMMAND})
  set_tests_properties(${ARG_NAME} PROPERTIES
    ENVIRONMENT "CARTOMATIC_DATA=${CARTOMATIC_DATA}" LABELS bench TIMEOUT ${ARG_TIMEOUT}
    SKIP_RETURN_CODE 77)
endfunction()

# --- Google Benchmarks (only with BUILD_TESTING, like the package) ---------
# Benchmark 1.7.1 (Debian 12) takes --benchmark_min_time as plain seconds.
# --check (bench_main.h): before timing, verify once what the benchmark
# computes; the smoke run fails on a wrong result, never on a slow one.
if(BUILD_TESTING)
  # raycast_bench --check: CastScan == CastExact on all 1.1 M beams of its 1024
  # poses, the grid traversal within 1e-5 m (2026-12-20: 0 differ).
  # distance_map_bench --check: the LUT stamps of its 64 scans == the exact
  # recompute in all 8 configurations (2026-12-20: worst 3e-8 m).
  foreach(_bench raycast_bench distance_map_bench)
    cartomatic_executable(${_bench} SOURCES ${_bench}.cpp
      DEPS cartomatic_core benchmark::benchmark ${OpenCV_LIBS})
    cartomatic_bench_test(NAME ${_bench} COMMAND ${_bench} --check --benchmark_min_time=0.01)
  endforeach()

  # rgbd_render_bench --check: noise-free RenderRgbd depth equals the exact 3D
  # ray cast within 1 mm on >= 99 % of 9,600 sampled pixels, level and tilted
  # mounts, and a noisy 160 x 120 RgbdImage <= 100 kB (figures: docs/benchmarks.md
  # "Simulated Kinect").
  cartomatic_executable(rgbd_render_bench SOURCES rgbd_render_bench.cpp
    DEPS cartomatic_sim cartomatic_dds benchmark::benchmark)
  cartomatic_bench_test(NAME rgbd_render_bench
    COMMAND rgbd_render_bench --check --benchmark_min_time=0.01)

  # scan_matcher_bench --check: over its 256 cases, mean error against the truth
  # <= 30 mm and at most 4 off by > 0.1 m (2026-12-20: 24.1 / 24.2 mm; 2 / 1).
  cartomatic_executable(scan_matcher_bench SOURCES scan_matcher_bench.cpp
    DEPS cartomatic_slam benchmark::benchmark ${OpenCV_LIBS})
  cartomatic_bench_test(NAME scan_matcher_bench
    COMMAND scan_matcher_bench --check --benchmark_min_time=0.01)

  # correlative_search_bench --check: on Intel (odd keyframes against the map of
  # the even ones) and MIT CSAIL (every 25th scan against Slam-O-matic's map),
  # searches from up to 1.2 m and 70° off in a ±1.5 m x ±80° window end within
  # 0.1 m and 2° of the truth in >= 85 % of cases, and branch and bound equals
  # the exhaustive lattice search on small windows (figures: docs/benchmarks.md).
  cartomatic_executable(correlative_search_bench SOURCES correlative_search_bench.cpp
    DEPS cartomatic_slam cartomatic_io benchmark::benchmark ${OpenCV_LIBS})
  cartomatic_bench_test(NAME correlative_search_bench
    COMMAND correlative_search_bench --check --benchmark_min_time=0.01)

  # minpos_bench --check, at subsample 4: all 16 robots' MinPos decisions the same
  # from stopped frontier wavefronts and from robot wavefronts; the binary-heap
  # Dijkstra's distances the wavefront's (2026-12-20: 16 of 16; 0 of 28,166 cells);
  # the pruned K-nearest-robots wave's decisions the full matrix's at subsamples 4
  # and 1 (2026-12-21: 16 of 16 both).
  cartomatic_executable(minpos_bench SOURCES minpos_bench.cpp
    DEPS cartomatic_exploration cartomatic_mapping cartomatic_sim benchmark::benchmark)
  cartomatic_bench_test(NAME minpos_bench COMMAND minpos_bench --check --benchmark_min_time=0.01)
endif()

# --- Robots ----------------------------------------------------------------
# Not a Google Benchmark: one 5-minute simulated drive per seed, printing its
# accuracy (docs/benchmarks.md). The smoke run drives 20 s (deterministic);
# 2026-12-20: ATE RMSE 0.0074 m, wall precision 1.000, recall 0.900.
cartomatic_executable(slam_drive_bench SOURCES slam_drive_bench.cpp
  DEPS cartomatic_sim cartomatic_slam cartomatic_control cartomatic_evaluation cartomatic_io
       ${OpenCV_LIBS})
cartomatic_bench_test(NAME slam_drive_bench COMMAND slam_drive_bench --seconds 20 --seeds 1
  --max-ate 0.010 --min-precision 0.98 --min-recall 0.88)

# Each robot's SLAM error in in-process fleet missions (robot/node/testing).
# Smoke: 3 robots for 30 simulated s, in lockstep (the figures repeat exactly);
# 2026-12-20: coverage 0.525, robot RMSE 0.022-0.031 m.
cartomatic_executable(fleet_slam_bench SOURCES fleet_slam_bench.cpp
  DEPS cartomatic_node cartomatic_sim)
cartomatic_bench_test(NAME fleet_slam_bench
  COMMAND fleet_slam_bench --runs 1 --seconds 30 --min-coverage 0.50 --max-rmse 0.04)

# The planning (paper §VI) and exploration (paper §V, Fig. 6) benchmarks are
# subcommands of `cartomatic` (robot/apps), run here on small generated buildings.
# bench-plan smoke: every one of its 10 + 10 + 2 segments finds a path (as on
# 2026-12-20); budgets far above the ~0.2 s / 1.7 s a segment takes, so that a
# loaded machine cannot fail it.
cartomatic_bench_test(NAME bench_plan_smoke
  COMMAND cartomatic bench-plan --points 11 --none-points 3 --seed 1 --rooms 4 --length 16
          --budget-ms 20000 --none-budget-ms 30000 --check)
# bench-explore smoke: each of its 8 runs (4 strategies x 1, 3 robots) reaches 99 % of the reachable area
# within 90 simulated s (deterministic; 2026-12-20: 51.4-63.8 s with one robot,
# 37.2-42.4 s with three).
cartomatic_bench_test(NAME bench_explore_smoke
  COMMAND cartomatic bench-explore --generated-rooms 4 --robots 1,3 --runs 1 --threads 2
          --max-time 90 --check --out ${CMAKE_CURRENT_BINARY_DIR}/bench_explore_smoke)

# --- Ground station --------------------------------------------------------
# Ingest rate of the SQLite mission store and the append-to-commit lag at a
# steady rate (the rows a crash can lose). Every run reads back every row it
# wrote and fails if one is missing or differs: the smoke run, 500 keyframes,
# 500 tile versions and 800 paced keyframes, reads back 1300 keyframes and 751
# tile versions equal to those written.
cartomatic_executable(gcs_store_bench SOURCES gcs_store_bench.cpp
  DEPS cartomatic_gcs_storage CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)
cartomatic_bench_test(NAME gcs_store_bench_smoke COMMAND gcs_store_bench --keyframes 500)

# Issue 18 §7, soak: repeated missions through one station (the real
# GroundStation, SQLite store and REST handler, in process, on a manual clock)
# for simulated hours; fails if open fds grow, RSS grows beyond
# --rss-mb-per-hour after the first hour, the database beyond --db-mb-per-hour
# or super-linearly, or an hour's request p99 exceeds --p99-ms. Smoke: 0.2
# simulated hours of 2-minute missions (6); the long run (4 h) is on demand
# (figures: docs/benchmarks.md "Soak and a full disk").
cartomatic_executable(gcs_soak_bench SOURCES gcs_soak_bench.cpp
  DEPS cartomatic_gcs_station_backend cartomatic_gcs_storage CLI11::CLI11
       nlohmann_json::nlohmann_json)
# The smoke's missions last 2 simulated minutes, a fifth of the default's: a
# mission writes about 2.2-2.4 MB (its keyframes, tiles and products) whatever
# its length, so the growth per simulated hour scales with the missions per
# hour: 65-70 MB/h here on 2026-12-21, on main and on the session's start
# commit alike, against the 64 MB/h meant for 10-minute missions. The bound is
# 100 MB/h for this mission length; the per-mission check (the last mission
# within 1.5x the first) is what catches a database that grows.
cartomatic_bench_test(NAME gcs_soak_bench_smoke
  COMMAND gcs_soak_bench --hours 0.2 --mission-minutes 2 --db-mb-per-hour 100 TIMEOUT 120)

# Live fan-out latency of /api/v1/live over the fake backend (gcs_server/http/testing):
# `gcs_live_bench --clients 1,10,50 --messages 200 [--json]`. Smoke: every client
# receives every one of 20 messages, once and in order (--check). At 10 Hz a
# frame coalesces only behind a write stalled 200 ms: on 2026-12-20 (load 4-5)
# 30 of 30 runs received 20/20 and 80/80; at the default 50 Hz 13 of 30 lost 1-3.
cartomatic_executable(gcs_live_bench SOURCES gcs_live_bench.cpp DEPS cartomatic_gcs_http_testing)
cartomatic_bench_test(NAME gcs_live_bench_smoke
  COMMAND gcs_live_bench --clients 1,4 --messages 20 --rate 10 --check TIMEOUT 120)

# End-to-end fleet-state latency through a real gcs-server (DDS RobotState ->
# WebSocket fleet frame): `gcs_latency_bench --clients 1,10,50 --samples 300 [--json]`.
# Every run fails unless every client was shown every sample (a fleet frame
# whose t covers its stamp; the station's tick coalesces samples by design):
# the smoke run's 30 + 60 (client, sample) pairs, all reported on 2026-12-20.
cartomatic_executable(gcs_latency_bench SOURCES gcs_latency_bench.cpp
  DEPS cartomatic_dds cartomatic_gcs_http_testing cartomatic_gcs_http cartomatic_http_client
       cartomatic_process CLI11::CLI11 nlohmann_json::nlohmann_json)
add_dependencies(gcs_latency_bench gcs-server)
cartomatic_bench_test(NAME gcs_latency_bench_smoke
  COMMAND gcs_latency_bench --clients 1,2 --samples 30 --domain 93 TIMEOUT 120)

# The station's global map of a stored mission against the floor plan
# (docs/benchmarks.md). No smoke run: it needs a mission database.
cartomatic_executable(gcs_map_bench SOURCES gcs_map_bench.cpp
  DEPS cartomatic_mapping cartomatic_gcs_station cartomatic_gcs_storage cartomatic_evaluation
       cartomatic_sim cartomatic_io CLI11::CLI11 nlohmann_json::nlohmann_json)

# pose_graph_bench --check: the M3500-like graph (3500 poses, seed 3500) solved
# from dead reckoning within 0.35 m RMSE of the truth (defaults; 2026-12-20:
# 0.276) and 0.15 m without the robust loss (0.116), cost per edge <= 2
# (docs/benchmarks.md "Loop closure and the pose graph"). The CSAIL graph is
# timed with --g2o=PATH (cartomatic slam's pose_graph.g2o), not in the smoke run.
if(BUILD_TESTING)
  cartomatic_executable(pose_graph_bench SOURCES pose_graph_bench.cpp
    DEPS cartomatic_mapping cartomatic_io benchmark::benchmark)
  cartomatic_bench_test(NAME pose_graph_bench
    COMMAND pose_graph_bench --check --benchmark_filter=NONE)
endif()
# The coloured 3D map against the world's true surfaces (issue 14 §4,
# docs/map3d.md): one robot's drive in the generated building, its RGB-D
# keyframes at the true and at the SLAM poses. `map3d_bench --seconds 120
# [--json]`. Smoke (--check): a 60 s drive meets the targets at true poses
# (mean <= 2 cm, p95 <= 5 cm, coverage >= 90 %).
# `map3d_bench --ply map3d.ply --scenario S --trajectories trajectories.json [--check]`
# (map3d_mission.cpp): a mission's bundle against the same targets (issue 14 §4 over DDS).
# `map3d_bench --db missions.db --mission 1 --scenario S --truth-dir OUT/trajectories`
# (map3d_keyframes.cpp): a mission's stored keyframes at the served and at the true poses.
# `map3d_bench --keyframer-replay OUT/trajectories --scenario S` (map3d_keyframer_replay.cpp,
# rgbd5): the node's RGB-D keyframe rule replayed on a mission's estimated trajectories.
cartomatic_executable(map3d_bench SOURCES map3d_bench.cpp map3d_mission.cpp map3d_keyframes.cpp
  map3d_keyframer_replay.cpp
  DEPS cartomatic_sim cartomatic_slam cartomatic_control cartomatic_evaluation cartomatic_node
       cartomatic_dds cartomatic_io cartomatic_sim_dds cartomatic_gcs_station cartomatic_gcs_storage
       CLI11::CLI11 nlohmann_json::nlohmann_json)
cartomatic_bench_test(NAME map3d_bench_smoke COMMAND map3d_bench --check TIMEOUT 600)
# Optional: OctoMap's ColorOcTree on the same keyframes (--octomap), for the
# comparison in docs/map3d.md; only the benchmark links it.
find_package(octomap QUIET)
if(octomap_FOUND)
  target_include_directories(map3d_bench SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
  target_link_libraries(map3d_bench PRIVATE ${OCTOMAP_LIBRARIES})
  target_compile_definitions(map3d_bench PRIVATE CARTOMATIC_HAVE_OCTOMAP=1)
endif()

# The dashboard's 3D view in headless Chromium (SwiftShader WebGL) on synthetic PLYs
# of N points, the station's API answered in the page: `node view3d_bench.mjs --points
# 50000,150000,300000` prints parse and draw times (docs/benchmarks.md). Smoke (--check):
# each size shows exactly N points covering >= 5 % of the canvas. Skips (77) without
# Chromium or a built web/dist.
find_program(NODE_EXECUTABLE node)
if(NODE_EXECUTABLE)
  cartomatic_bench_test(NAME view3d_bench_smoke
    COMMAND ${NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/view3d_bench.mjs
      --points 20000,150000 --frames 3 --check
      --out ${CMAKE_BINARY_DIR}/test-artifacts/view3d_bench TIMEOUT 180)
endif()
# --- Perception --------------------------------------------------------------
# LIDAR–Kinect calibration (issue 14 §3, paper §IV): 20 random mis-mounts (±5°,
# ±5 cm), noise on, each in a room of its own generated building, the robot
# turning in place; --check: every case calibrates, every angle within 0.2°,
# every offset within 1 cm (figures: docs/benchmarks.md "Calibration").
cartomatic_executable(calibration_bench SOURCES calibration_bench.cpp
  DEPS cartomatic_perception cartomatic_sim)
# The smoke run renders at 320 x 240 (all 20 cases; ~1 min); the recorded
# figures are at 640 x 480.
cartomatic_bench_test(NAME calibration_bench
  COMMAND calibration_bench --check --width 320 --height 240 TIMEOUT 900)

# The topological map against the generated buildings' truth (issue 15 §3,
# docs/topology.md): 20 buildings of 6..30 rooms, true and partial maps, both
# segmentation methods, and the hospital map's final and update times.
# `topology_bench [--seeds N] [--method distance|morphological|both] [--map
# ros.yaml --picture out.png]`. Smoke (--check): the distance method's mean
# per-room precision and recall >= 0.90 on true and partial maps, doors F1 >=
# 0.95 within 0.2 m and width within 0.1 m, on 6 buildings (times printed, not
# asserted: they are benchmark figures).
cartomatic_executable(topology_bench SOURCES topology_bench.cpp
  DEPS cartomatic_topology cartomatic_sim cartomatic_io CLI11::CLI11 ${OpenCV_LIBS})
# walls5: --explore (partial maps of an in-process 5-robot exploration).
target_link_libraries(topology_bench PRIVATE cartomatic_exploration_sim)
cartomatic_bench_test(NAME topology_bench
  COMMAND topology_bench --check --method distance --seeds 6 TIMEOUT 600)
# --- Foxglove endpoint (issue 19 §1) ------------------------------------------
# Fleet-state latency at 50 clients of the npm @foxglove/ws-protocol client
# against a real mission (domain 79) and bytes per map update (figures:
# docs/benchmarks.md "Foxglove endpoint and MCAP", "Foxglove at 50 clients").
# The clients run in 2 worker threads (5 before fox6). The smoke's --check does not depend on
# the machine's load: every client gets its samples in the station's order
# without being dropped, tile updates < 6.5 kB, and the station's CPU per
# delivered /fleet message <= 1.5 ms (everything the station does, divided:
# 0.15-0.19 ms measured at load 25-30); no latency bound (--p99-ms 0; the
# 30 ms target is measured on an idle machine). Skips (77) without
# web/node_modules. fox6: --decode 10 (every 10th /fleet message decoded, the
# rest timed from the header) also checks that a decoded message's header log
# time is its wall_ns (the fleet state's build time).
if(NODE_EXECUTABLE AND BUILD_TESTING)
  cartomatic_bench_test(NAME foxglove_latency_bench_smoke
    COMMAND ${NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/foxglove_latency_bench.mjs
      --bin $<TARGET_FILE_DIR:cartomatic> --clients 50 --samples 100 --domain 79 --check --p99-ms 0
      --cpu-us-per-message 1500 --decode 10
    TIMEOUT 600)
  set_tests_properties(foxglove_latency_bench_smoke PROPERTIES SKIP_RETURN_CODE 77
    RESOURCE_LOCK cartomatic_mission)
endif()
# Objects (issue 16, docs/objects.md): the classifier on unseen instances
# against the nearest-colour-and-size baseline, detection precision / recall
# / class / position per view and per object on rendered views of a
# generated building (residual mis-mount, SLAM-like pose noise), the cost per
# RGB-D frame. `objects_bench [--seed S] [--building-seed S] [--rooms N]`.
# Smoke (--check): the thresholds in objects_bench.cpp's Flags.
cartomatic_executable(objects_bench SOURCES objects_bench.cpp DEPS cartomatic_object_training)
cartomatic_bench_test(NAME objects_bench_smoke COMMAND objects_bench --check TIMEOUT 900)

# Issue 16 §3: the station's object fusion on the robots' real detections
# (5 robots' views of a generated building, rendered, detected, classified,
# through the wire, fused): precision, recall, class, position, bandwidth,
# fusion rate. Smoke (--check): the thresholds in objects_fusion_bench.cpp.
cartomatic_executable(objects_fusion_bench SOURCES objects_fusion_bench.cpp
  DEPS cartomatic_object_training cartomatic_gcs_station cartomatic_dds)
cartomatic_bench_test(NAME objects_fusion_bench_smoke COMMAND objects_fusion_bench --check
  TIMEOUT 900)
# --- Walls (issue 15 §2) -------------------------------------------------------
# walls_bench: generated building with mixed materials (glass_fraction 0.3),
# keyframes of 5 robots on a grid of free-space poses with pose errors, the
# station's map builder and ExtractWalls, scored against the World3D faces
# (docs/walls.md, docs/benchmarks.md "Walls"). Smoke (--check): regression
# bounds on seed 1 (found >= 97.5 %, precision >= 98.5 %, offset <= 1 cm, type
# >= 97 % by length; 2026-12-21, walls4: 0.990, 0.996, 2.3 mm, 1.000). The issue's
# targets: --check --targets (figures on held-out seeds in docs/benchmarks.md).
# --picture FILE draws where the found, missed and false lengths are; --misses
# lists the missed stretches. Walls of a map file: `cartomatic walls`.
cartomatic_executable(walls_bench SOURCES walls_bench.cpp
  DEPS cartomatic_sim cartomatic_evaluation cartomatic_mapping cartomatic_dds cartomatic_io CLI11::CLI11
       nlohmann_json::nlohmann_json)
cartomatic_bench_test(NAME walls_bench_smoke COMMAND walls_bench --check TIMEOUT 600)

# Issue 19 §3: CPU and bandwidth of cartomatic-ros2-bridge per robot at the
# fleet's rates (docs/benchmarks.md "ROS 2 bridge"):
# `ros2_bridge_bench --bridge PATH --robots 5 --seconds 20`. Smoke (--check):
# 2 robots for 3 s, >= 80 % of the scans reach the ROS side (best-effort fleet
# scans) and a map arrives. DDS domain 87, its resource lock
# (gcs_ros2_bridge_test, which shared it, is on 45 since fox6).
cartomatic_executable(ros2_bridge_bench SOURCES ros2_bridge_bench.cpp
  DEPS cartomatic_gcs_ros2_bridge cartomatic_process CLI11::CLI11 nlohmann_json::nlohmann_json)
add_dependencies(ros2_bridge_bench cartomatic-ros2-bridge)
cartomatic_bench_test(NAME ros2_bridge_bench_smoke
  COMMAND ros2_bridge_bench --bridge $<TARGET_FILE:cartomatic-ros2-bridge> --robots 2
    --seconds 3 --domain 87 --check --min-delivered 0.8 TIMEOUT 120)
if(TEST ros2_bridge_bench_smoke)
  set_tests_properties(ros2_bridge_bench_smoke PROPERTIES RESOURCE_LOCK dds_domain_87)
endif()

# Issue 16 leftovers (objects4): the objects of a 5-robot mission over DDS
# (`cartomatic mission`, RGB-D on, the build's detector, the station fusing),
# a generated building of 8 rooms with >= 30 objects of 6 classes: precision,
# recall, class, position of the confirmed objects, none twice; detections'
# bandwidth per robot, the station's fusion rate, the detector's CPU per frame.
# Long run on demand: `objects_mission_bench --mission-seconds 300` (domain 78).
# Smoke: 30 s of mission, --check (loose bounds in objects_mission_bench.cpp).
if(BUILD_TESTING)
  cartomatic_executable(objects_mission_bench SOURCES objects_mission_bench.cpp
    DEPS cartomatic_sim_dds cartomatic_process cartomatic_io nlohmann_json::nlohmann_json
      cartomatic_objects_scoring)
  add_dependencies(objects_mission_bench cartomatic cartomatic-sim minirex-node gcs-server
    objects_model)
  cartomatic_bench_test(NAME objects_mission_bench_smoke
    COMMAND objects_mission_bench --mission-seconds 30 --domain 78 --check
      --out ${CMAKE_CURRENT_BINARY_DIR}/objects_mission_bench_smoke TIMEOUT 600)
  set_tests_properties(objects_mission_bench_smoke PROPERTIES RESOURCE_LOCK cartomatic_mission)
endif()

# --- Scale (issue 17 §4) -------------------------------------------------------
# scale_bench: whole lockstep missions of `cartomatic mission` (with the ground
# station) at several robot counts: real-time factor, CPU, bandwidth per robot,
# memory per node, the station's database size, and the plot of docs/benchmarks.md
# "Scale" (`scale_bench --robots 1,2,5,10,20 --svg docs/scale_robots.svg`). Smoke
# (--check): the small 6-room building, 1 and 2 robots for 40 simulated s each
# without the station (--no-station: gcs-server is then not needed), no failure,
# bandwidth <= 20 kB/s per robot, coverage >= 35 %, a plot of both runs. DDS
# domain 101; one mission at a time (RESOURCE_LOCK cartomatic_mission). With the
# station (the default) gcs-server must be built too.
cartomatic_executable(scale_bench SOURCES scale_bench.cpp
  DEPS cartomatic_sim cartomatic_io cartomatic_process CLI11::CLI11 nlohmann_json::nlohmann_json)
add_dependencies(scale_bench cartomatic cartomatic-sim minirex-node)
cartomatic_bench_test(NAME scale_bench_smoke
  COMMAND scale_bench --world small --robots 1,2 --time-limit 40 --domain 101
    --out scale_bench_out --svg scale_bench_out/scale.svg --min-coverage 0.35 --no-station --check
  TIMEOUT 180)
if(TEST scale_bench_smoke)
  set_tests_properties(scale_bench_smoke PROPERTIES RESOURCE_LOCK cartomatic_mission)
endif()

# The front end at rest and through the calibration spin, at the missions'
# start poses (issue 14, rgbd11). Smoke: the hospital's five starts, 390° spin,
# the node's sub-cell surfaces; 2026-12-21: max 0.108° after the spin (seed 1),
# the cell-centre cost 0.260°.
cartomatic_executable(slam_rest_bench SOURCES slam_rest_bench.cpp
  DEPS cartomatic_sim cartomatic_slam cartomatic_io ${OpenCV_LIBS})
cartomatic_bench_test(NAME slam_rest_bench COMMAND slam_rest_bench --max-heading 0.2)
