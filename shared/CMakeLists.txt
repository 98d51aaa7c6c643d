add_subdirectory(core)
add_subdirectory(testing)
add_subdirectory(io)
add_subdirectory(process)
