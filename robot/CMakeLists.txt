add_subdirectory(slam)
add_subdirectory(sim)
add_subdirectory(apps)
