# Shared test helpers.
add_library(digitus_test_alloc STATIC alloc_counter.cpp)
target_include_directories(digitus_test_alloc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
