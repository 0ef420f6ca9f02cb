# Shared test helpers.
add_library(digitus_test_alloc STATIC alloc_counter.cpp)
target_include_directories(digitus_test_alloc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# Header-only helpers (fake_bus.hpp, log_capture.hpp).
add_library(digitus_test_support INTERFACE)
target_include_directories(digitus_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
