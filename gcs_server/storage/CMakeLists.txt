# Layer 3 (adapter): the ground station's mission store (design brief
# "SQLite") — SQLite with WAL, versioned schema and one batching writer
# thread, plus an in-memory implementation behind the same interface.
cartomatic_library(cartomatic_gcs_storage LAYER adapter
  SOURCES
    memory_mission_store.cpp
    sqlite_mission_store.cpp
    sqlite_reads.cpp
    sqlite_rows.cpp
    sqlite_writer.cpp
    sqlite_db.cpp
    schema.cpp
    zlib_codec.cpp
    data_folder.cpp
  PUBLIC_DEPS cartomatic_core
  PRIVATE_DEPS SQLite::SQLite3 ZLIB::ZLIB Threads::Threads)

# Shared behaviour, run against both implementations (typed tests).
add_unit_test(NAME gcs_store_mission_store_test SOURCES mission_store_test.cpp
  DEPS cartomatic_gcs_storage)
# SQLite only: reopen, schema versions, foreign files, kill-and-restart, queue
# bound. Opens the files by hand with SQLite to set them up.
add_unit_test(NAME gcs_store_sqlite_test SOURCES sqlite_mission_store_test.cpp
  DEPS cartomatic_gcs_storage SQLite::SQLite3)
add_unit_test(NAME gcs_store_schema_test SOURCES schema_test.cpp
  DEPS cartomatic_gcs_storage SQLite::SQLite3)
add_unit_test(NAME gcs_store_zlib_codec_test SOURCES zlib_codec_test.cpp
  DEPS cartomatic_gcs_storage ZLIB::ZLIB)
# Issue 18: the data folder's modes narrowed at start.
add_unit_test(NAME gcs_store_data_folder_test SOURCES data_folder_test.cpp
  DEPS cartomatic_gcs_storage)
