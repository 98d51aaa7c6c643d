# Layer 2 (algorithm): the ground station's domain — mission control, the
# fleet, the global map and its pose graph (a worker thread), coverage, mission
# end, keyframe ingest — answering in
# typed values (station_types.h). The store is reached through its interface
# (mission_store.h, implemented in gcs_server/storage); no SQLite, sockets,
# JSON or files here.
cartomatic_library(cartomatic_gcs_station LAYER algorithm
  SOURCES
    ground_station.cpp
    ground_station_reads.cpp
    ground_station_adoption.cpp
    ground_station_delivery.cpp
    ground_station_placement.cpp  # Issue 17 §6: the start dialog.
    station_placement.cpp
    keyframe_ledger.cpp
    mission_adoption.cpp
    mission_archive.cpp
    station_types.cpp
    store_rows.cpp
    station_graph.cpp
    pose_corrections.cpp  # Issue 14 §4: a stored mission's best poses.
    station_graph_glue.cpp
    station_map3d.cpp
    station_map3d_glue.cpp
    # Issue 15 §3–4: the topological map.
    station_topology.cpp
    station_topology_glue.cpp
    station_guard.cpp
    station_recording_glue.cpp
    object_fusion.cpp  # Issue 16 §3-4.
    station_objects.cpp
    station_objects_glue.cpp
    station_walls.cpp
    station_walls_glue.cpp
    station_clock.cpp  # harden5: one robot's stamps cannot jump the mission clock.
  PUBLIC_DEPS cartomatic_gcs_fleet cartomatic_mapping cartomatic_core
    cartomatic_topology
  PRIVATE_DEPS Threads::Threads)

# The domain against the in-memory store, and the SIGKILL restart on SQLite.
add_unit_test(NAME gcs_station_test SOURCES ground_station_test.cpp
  DEPS cartomatic_gcs_station cartomatic_gcs_storage)
# Issue 18 §2: far keyframes, robots that never come back, security alerts,
# request latency while the map works.
add_unit_test(NAME gcs_station_guard_test SOURCES station_guard_test.cpp
  station_disk_full_test.cpp  # Issue 18 §7: a full disk under the store (tmpfs).
  station_clock_test.cpp  # harden5: a robot's clock far ahead of the fleet's.
  DEPS cartomatic_gcs_station cartomatic_gcs_storage)
add_unit_test(NAME gcs_station_adoption_test SOURCES ground_station_adoption_test.cpp
  DEPS cartomatic_gcs_station cartomatic_gcs_storage)
# Issue 17 §6: placements checked, numbered, answered and expired; the station's side.
add_unit_test(NAME gcs_station_placement_test SOURCES station_placement_test.cpp
  DEPS cartomatic_gcs_station cartomatic_gcs_storage)
add_unit_test(NAME gcs_station_store_rows_test SOURCES store_rows_test.cpp
  DEPS cartomatic_gcs_station)
add_unit_test(NAME gcs_station_keyframe_ledger_test SOURCES keyframe_ledger_test.cpp
  DEPS cartomatic_gcs_station)
add_unit_test(NAME gcs_station_mission_adoption_test SOURCES mission_adoption_test.cpp
  DEPS cartomatic_gcs_station)
add_unit_test(NAME gcs_station_graph_test SOURCES station_graph_test.cpp
  DEPS cartomatic_gcs_station)
add_unit_test(NAME gcs_station_map3d_test SOURCES station_map3d_test.cpp DEPS cartomatic_gcs_station)
add_unit_test(NAME gcs_station_topology_test SOURCES station_topology_test.cpp
  DEPS cartomatic_gcs_station)
# Issue 14 §4: the 3D map survives a station restart (RGB-D keyframes in SQLite).
add_unit_test(NAME gcs_station_map3d_restart_test SOURCES station_map3d_restart_test.cpp
  DEPS cartomatic_gcs_station cartomatic_gcs_storage)
add_unit_test(NAME gcs_station_objects_test SOURCES station_objects_test.cpp
  DEPS cartomatic_gcs_station)  # Issue 16 §3.
