# Layer 3 (adapter): file formats in and out of the core types — ROS map_server
# maps, CARMEN and Paris Mines SLAM logs, PLY point clouds, g2o pose graphs, the robots'
# keyframe journal.
find_package(ZLIB REQUIRED)
# Issue 17 §2: PNG through libpng (Debian libpng-dev), not OpenCV's imgcodecs,
# whose GDAL/HDF5 dependencies cost every command ~0.2 s at start-up.
find_package(PNG REQUIRED)

cartomatic_library(cartomatic_io LAYER adapter
  SOURCES
    file_util.cpp
    line_reader.cpp
    text_fields.cpp
    ros_map.cpp
    carmen_log.cpp
    mines_log.cpp
    ply_writer.cpp
    trajectory_file.cpp
    pose_graph_io.cpp
    relations_file.cpp
    line_plot.cpp
    zip_archive.cpp
    keyframe_journal.cpp
    mcap_writer.cpp
    rgb_png.cpp  # Issue 16 §4.
    image_codec.cpp  # Issue 17 §2.
  PUBLIC_DEPS cartomatic_core cartomatic_mapping
  PRIVATE_DEPS opencv_core opencv_imgproc PNG::PNG yaml-cpp ZLIB::ZLIB)
# Issue 19 §2: MCAP chunks compressed with zstd when Debian's libzstd-dev is
# installed (deploy installs it); without it the writer offers no compression.
find_path(CARTOMATIC_ZSTD_INCLUDE zstd.h)
find_library(CARTOMATIC_ZSTD_LIBRARY zstd)
if(CARTOMATIC_ZSTD_INCLUDE AND CARTOMATIC_ZSTD_LIBRARY)
  target_compile_definitions(cartomatic_io PRIVATE CARTOMATIC_HAVE_ZSTD=1)
  target_include_directories(cartomatic_io SYSTEM PRIVATE ${CARTOMATIC_ZSTD_INCLUDE})
  target_link_libraries(cartomatic_io PRIVATE ${CARTOMATIC_ZSTD_LIBRARY})
else()
  message(STATUS "libzstd not found: MCAP files are written uncompressed")
endif()

add_unit_test(NAME io_file_util_test SOURCES file_util_test.cpp DEPS cartomatic_io)
add_unit_test(NAME io_text_fields_test SOURCES text_fields_test.cpp DEPS cartomatic_io)
# The map tests hand-make 16-bit, RGB and alpha PNGs with OpenCV.
add_unit_test(NAME io_ros_map_test SOURCES ros_map_test.cpp
  DEPS cartomatic_io opencv_core opencv_imgcodecs yaml-cpp)
# The CARMEN tests write a small .gz with zlib.
add_unit_test(NAME io_carmen_log_test SOURCES carmen_log_test.cpp DEPS cartomatic_io ZLIB::ZLIB)
add_unit_test(NAME io_mines_log_test SOURCES mines_log_test.cpp DEPS cartomatic_io)
add_unit_test(NAME io_ply_writer_test SOURCES ply_writer_test.cpp DEPS cartomatic_io)
add_unit_test(NAME io_trajectory_file_test SOURCES trajectory_file_test.cpp DEPS cartomatic_io)
add_unit_test(NAME io_relations_file_test SOURCES relations_file_test.cpp DEPS cartomatic_io)
# The plot tests decode the PNG with OpenCV.
add_unit_test(NAME io_line_plot_test SOURCES line_plot_test.cpp
  DEPS cartomatic_io opencv_core opencv_imgcodecs)
# Checked against Info-ZIP's unzip, when installed.
add_unit_test(NAME io_zip_archive_test SOURCES zip_archive_test.cpp DEPS cartomatic_io)
add_unit_test(NAME io_pose_graph_io_test SOURCES pose_graph_io_test.cpp DEPS cartomatic_io)
add_unit_test(NAME io_keyframe_journal_test SOURCES keyframe_journal_test.cpp DEPS cartomatic_io)
# Issue 19 §2: the MCAP writer's records read back field by field (the npm
# reader @mcap/core checks the exported files in tests/e2e/mcap_readback.mjs).
add_unit_test(NAME io_mcap_writer_test SOURCES mcap_writer_test.cpp DEPS cartomatic_io ZLIB::ZLIB)
add_unit_test(NAME io_rgb_png_test SOURCES rgb_png_test.cpp
  DEPS cartomatic_io opencv_core opencv_imgcodecs)  # Issue 16 §4.
# Issue 17 §2: libpng's decoding and encoding checked against OpenCV's.
add_unit_test(NAME io_image_codec_test SOURCES image_codec_test.cpp
  DEPS cartomatic_io opencv_core opencv_imgcodecs)
