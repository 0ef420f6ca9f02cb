# A downstream project of the installed digitus-dev package (tests/package/install_test.sh):
# find_package(digitus) must give the exported targets, and a program must link against them.
cmake_minimum_required(VERSION 3.25)
project(digitus_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(digitus 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE digitus::controller)
