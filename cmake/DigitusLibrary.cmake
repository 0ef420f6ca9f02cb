# digitus_add_library(<name> [INTERFACE] [NO_INSTALL] [SOURCES <files...>]
#                     [PUBLIC <deps...>] [PRIVATE <deps...>])
# One project library: the target digitus_<name> and its alias digitus::<name>, the calling
# folder's include/ as the public (INTERFACE for header-only) include directory (the install
# tree's include/ once installed), digitus::warnings linked privately (not for INTERFACE
# libraries), PUBLIC/PRIVATE deps linked, and the target (export set digitusTargets) and the
# folder's include/ installed (component "libraries", the digitus-dev package). INTERFACE: header-only, no SOURCES, no PRIVATE deps, PUBLIC deps
# become INTERFACE. NO_INSTALL: neither the target nor include/ is installed (a tool's library
# that is not part of the exported package). Anything else a folder needs (generated sources,
# compile definitions, executables, install(FILES ...)) stays in its CMakeLists.txt.
function(digitus_add_library name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "INTERFACE;NO_INSTALL" "" "SOURCES;PUBLIC;PRIVATE")
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "digitus_add_library(${name}): unknown arguments ${arg_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT TARGET digitus::warnings)
    message(FATAL_ERROR "digitus_add_library(${name}): digitus::warnings must be defined first")
  endif()
  if(NOT DEFINED CMAKE_INSTALL_INCLUDEDIR)
    message(FATAL_ERROR "digitus_add_library(${name}): include(GNUInstallDirs) first")
  endif()

  set(target digitus_${name})
  if(arg_INTERFACE)
    if(arg_SOURCES OR arg_PRIVATE)
      message(FATAL_ERROR "digitus_add_library(${name} INTERFACE): no SOURCES or PRIVATE deps")
    endif()
    add_library(${target} INTERFACE)
    set(scope INTERFACE)
  else()
    if(NOT arg_SOURCES)
      message(FATAL_ERROR "digitus_add_library(${name}): SOURCES required (or INTERFACE)")
    endif()
    add_library(${target} ${arg_SOURCES})
    set(scope PUBLIC)
  endif()
  add_library(digitus::${name} ALIAS ${target})
  # Installed as digitus::<name> too (find_package(digitus)), the same name as the alias here.
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})

  target_include_directories(${target} ${scope}
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  if(arg_PUBLIC)
    target_link_libraries(${target} ${scope} ${arg_PUBLIC})
  endif()
  if(NOT arg_INTERFACE)
    target_link_libraries(${target} PRIVATE ${arg_PRIVATE} digitus::warnings)
  endif()

  if(NOT arg_NO_INSTALL)
    # Component "libraries": the digitus-dev package (CPack, top-level CMakeLists.txt); the
    # programs and their data are in the default component "nodes" (package digitus).
    install(TARGETS ${target} EXPORT digitusTargets COMPONENT libraries)
    install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
            COMPONENT libraries)
  endif()
endfunction()
