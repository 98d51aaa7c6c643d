# Layer 2 (algorithm): mapping that the robots and the station share — scan
# insertion, grid <-> tiles at a level, frontier detection, the mission's
# global map, Slam-O-matic's Nelder–Mead scan matcher (paper §II, Eq. 1), the
# correlative branch-and-bound search (Hess et al. 2016, §V), the pose graph
# and its sparse pose adjustment (Konolige 2010), loop closure, and the
# point-to-line refinement of scan poses (Censi 2008), the station's fleet
# pose graph map, the coloured 3D voxel map (issue 14). No I/O.
cartomatic_library(cartomatic_mapping LAYER algorithm
  SOURCES
    scan_insertion.cpp
    grid_tiles.cpp
    frontier_detection.cpp
    global_map.cpp
    nelder_mead_scan_matcher.cpp
    correlative_search.cpp
    pose_graph.cpp
    loop_closure.cpp
    scan_refinement.cpp
    fleet_graph_map.cpp
    color_map3d.cpp
    walls.cpp
    walls_refine.cpp  # Issue 15 (walls4): type splits, collinear joins.
    walls_colour.cpp  # Issue 15 (walls5): colour as a type cue.
  PUBLIC_DEPS cartomatic_core)

add_unit_test(NAME mapping_scan_insertion_test SOURCES scan_insertion_test.cpp
  DEPS cartomatic_mapping)
add_unit_test(NAME mapping_grid_tiles_test SOURCES grid_tiles_test.cpp DEPS cartomatic_mapping)
add_unit_test(NAME mapping_frontier_detection_test SOURCES frontier_detection_test.cpp
  DEPS cartomatic_mapping)
add_unit_test(NAME mapping_global_map_test SOURCES global_map_test.cpp DEPS cartomatic_mapping)
add_unit_test(NAME mapping_nelder_mead_test SOURCES nelder_mead_test.cpp DEPS cartomatic_mapping)
add_unit_test(NAME mapping_scan_matcher_test SOURCES nelder_mead_scan_matcher_test.cpp
  DEPS cartomatic_mapping)
add_unit_test(NAME mapping_correlative_search_test SOURCES correlative_search_test.cpp
  DEPS cartomatic_mapping)
add_unit_test(NAME mapping_pose_graph_test SOURCES pose_graph_test.cpp DEPS cartomatic_mapping)
add_unit_test(NAME mapping_scan_refinement_test SOURCES scan_refinement_test.cpp
  DEPS cartomatic_mapping)
add_unit_test(NAME mapping_fleet_graph_map_test SOURCES fleet_graph_map_test.cpp
  DEPS cartomatic_mapping)
add_unit_test(NAME mapping_loop_closure_test SOURCES loop_closure_test.cpp DEPS cartomatic_mapping)
add_unit_test(NAME mapping_color_map3d_test SOURCES color_map3d_test.cpp DEPS cartomatic_mapping)

# The topological map (issue 15 §3): rooms, corridors, doors and their graph
# segmented from a 2D map (topology.h). A library of its own since it needs
# OpenCV's image processing, which the rest of the mapping does not.
cartomatic_library(cartomatic_topology LAYER algorithm
  SOURCES topology.cpp
  PUBLIC_DEPS cartomatic_core opencv_core opencv_imgproc)
add_unit_test(NAME mapping_topology_test SOURCES topology_test.cpp DEPS cartomatic_topology)
# Issue 15 §2–5: the walls and the topology as files' contents (walls.geojson,
# topology.json), one writer for the station and `cartomatic walls`.
cartomatic_library(cartomatic_map_products LAYER algorithm
  SOURCES map_products.cpp
  PUBLIC_DEPS cartomatic_mapping cartomatic_topology
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
add_unit_test(NAME mapping_map_products_test SOURCES map_products_test.cpp
  DEPS cartomatic_map_products nlohmann_json::nlohmann_json)
# Issue 15 §2: walls with location and type.
add_unit_test(NAME mapping_walls_test SOURCES walls_test.cpp walls_colour_test.cpp  # walls5
  DEPS cartomatic_mapping)
