#Test - only helpers : domain matchers and access to the reference data.
add_library(cartomatic_testing STATIC test_data.cpp)
    target_include_directories(cartomatic_testing PUBLIC ${CMAKE_SOURCE_DIR})
        target_compile_options(cartomatic_testing PRIVATE ${CARTOMATIC_WARNINGS})
            target_link_libraries(cartomatic_testing PUBLIC cartomatic_core GTest::gmock)
