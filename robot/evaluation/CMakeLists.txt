# Layer 2: SLAM accuracy evaluation (Kümmerle et al. 2009 relation metric). No I/O.
cartomatic_library(cartomatic_evaluation LAYER algorithm
  SOURCES
    relation_metric.cpp
    reference_relations.cpp
    map_accuracy.cpp
    coverage.cpp
    map_agreement.cpp
    surface_accuracy.cpp
    wall_evaluation.cpp
  PUBLIC_DEPS cartomatic_core cartomatic_mapping)

add_unit_test(NAME evaluation_relation_metric_test SOURCES relation_metric_test.cpp
  DEPS cartomatic_evaluation)
add_unit_test(NAME evaluation_reference_relations_test SOURCES reference_relations_test.cpp
  DEPS cartomatic_evaluation)
# Real logs (../shared/data/slam): reads them with the io readers.
add_unit_test(NAME evaluation_real_data_test SOURCES real_data_test.cpp
  DEPS cartomatic_evaluation cartomatic_io)
add_unit_test(NAME evaluation_map_accuracy_test SOURCES map_accuracy_test.cpp
  DEPS cartomatic_evaluation)
add_unit_test(NAME evaluation_coverage_test SOURCES coverage_test.cpp DEPS cartomatic_evaluation)
add_unit_test(NAME evaluation_map_agreement_test SOURCES map_agreement_test.cpp
  DEPS cartomatic_evaluation)
# Issue 14 §4: a 3D map's points against the world's true surfaces.
add_unit_test(NAME evaluation_surface_accuracy_test SOURCES surface_accuracy_test.cpp
  DEPS cartomatic_evaluation)
