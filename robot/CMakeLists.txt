add_subdirectory(slam)
add_subdirectory(evaluation)
add_subdirectory(sim)
add_subdirectory(apps)
