cmake_minimum_required(VERSION 3.25)
project(digitus VERSION 0.1.0 DESCRIPTION "Control stack for multi-DoF prosthetic hands"
        LANGUAGES C CXX)  # C: Cyclone's idlc generates C99

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(CTest)  # defines BUILD_TESTING
# install() without COMPONENT: the programs, their data and the board files, package "digitus"
# (CPack at the end of this file); the libraries say COMPONENT libraries (digitus-dev).
set(CMAKE_INSTALL_DEFAULT_COMPONENT_NAME nodes)

option(DIGITUS_BUILD_BENCH "Build the benchmark programs (bench/)" ON)
option(DIGITUS_WITH_FASTDDS "Build the Fast DDS adapter of the bus" ON)
option(DIGITUS_WITH_CYCLONEDDS "Build the Cyclone DDS adapter of the bus" ON)
# Real recordings the tests and examples read (never copied into the project).
set(DIGITUS_SHARED_DATA "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder with the shared real recordings (dcmotor_*.csv, uci_emg_*.txt)")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

# Warnings for the project's own targets only.
add_library(digitus_warnings INTERFACE)
target_compile_options(digitus_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wold-style-cast -Wno-deprecated-copy)
add_library(digitus::warnings ALIAS digitus_warnings)
install(TARGETS digitus_warnings EXPORT digitusTargets COMPONENT libraries)
# digitus_add_library(): one call per library folder (needs digitus::warnings, GNUInstallDirs).
include(cmake/DigitusLibrary.cmake)

# Layers (docs/architecture.md): numerical core first, middleware last.
add_subdirectory(common)
add_subdirectory(controller)
add_subdirectory(ident)
add_subdirectory(plant_sim)
add_subdirectory(sim)
add_subdirectory(trajectory)
add_subdirectory(intent)
add_subdirectory(idl)
add_subdirectory(nodes)
add_subdirectory(tools)
if(DIGITUS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()

include(CMakePackageConfigHelpers)
install(EXPORT digitusTargets NAMESPACE digitus:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/digitus
        COMPONENT libraries)
configure_package_config_file(cmake/digitusConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/digitusConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/digitus)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/digitusConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/digitusConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/digitusConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/digitus COMPONENT libraries)

# What a board needs beside the programs (docs/deploy.md): the unit templates digitus-launch
# --emit instantiates, the multi-board DDS XML and the manifests.
install(FILES deploy/systemd/digitus@.service deploy/systemd/digitus.target
        DESTINATION ${CMAKE_INSTALL_DATADIR}/digitus/systemd)
install(FILES deploy/dds/cyclonedds-multiboard.xml deploy/dds/fastdds-multiboard.xml
              deploy/dds/cyclonedds-loopback.xml deploy/dds/fastdds-loopback.xml
        DESTINATION ${CMAKE_INSTALL_DATADIR}/digitus/dds)
install(FILES deploy/manifests/two-board.yaml deploy/manifests/hand-wall.yaml
              deploy/manifests/hand-emg.yaml deploy/manifests/hand-lockstep.yaml
              deploy/manifests/ability-hand-emulated.yaml
        DESTINATION ${CMAKE_INSTALL_DATADIR}/digitus/manifests)

include(cmake/DigitusPackage.cmake)  # CPack: packages digitus and digitus-dev
