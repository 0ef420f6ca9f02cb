# Debian packages with CPack (docs/deploy.md), from a build tree:
#   cpack -G DEB --config build/CPackConfig.cmake -B build/packages
# digitus      (component "nodes"): the node programs, the tools, their data and the board
#              files (unit templates, DDS XML, manifests); Depends from dpkg-shlibdeps.
# digitus-dev  (component "libraries"): the static libraries, headers and the CMake package
#              (find_package(digitus)); Depends on digitus of the same version (the exported
#              targets name its programs and the IDL libraries) and on the -dev packages
#              digitusConfig.cmake finds.
# The binaries are stripped (CPACK_STRIP_FILES): RelWithDebInfo objects are ~10x larger.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME digitus)
set(CPACK_PACKAGE_VENDOR "Digitus")
set(CPACK_PACKAGE_CONTACT "Digitus developers <digitus@example.org>")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_RELEASE 1)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL nodes libraries)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_ENABLE_COMPONENT_DEPENDS OFF)

set(CPACK_DEBIAN_NODES_PACKAGE_NAME digitus)
set(CPACK_COMPONENT_NODES_DESCRIPTION
  "Digitus control stack for prosthetic hands: node programs and tools\n"
  "The DDS nodes (plant simulator, gateway, finger controllers, trajectory, intent, EMG source),\n"
  "digitus-launch (manifests, board files, run report), digitus-sim and the other tools, with\n"
  "the systemd unit templates and DDS profiles a board needs.")
set(CPACK_DEBIAN_LIBRARIES_PACKAGE_NAME digitus-dev)
set(CPACK_DEBIAN_LIBRARIES_PACKAGE_SECTION libdevel)
set(CPACK_COMPONENT_LIBRARIES_DESCRIPTION
  "Digitus control stack for prosthetic hands: libraries and headers\n"
  "Static libraries (controller, identification, plant simulator, trajectory, intent, bus),\n"
  "their headers and the CMake package: find_package(digitus) gives the digitus:: targets.")
# Static libraries: nothing for shlibdeps to find; the build dependencies instead.
set(_dev_depends "digitus (= ${PROJECT_VERSION}-1), libeigen3-dev, nlohmann-json3-dev, libyaml-cpp-dev, libcli11-dev")
if(DIGITUS_WITH_FASTDDS)
  string(APPEND _dev_depends ", libfastrtps-dev, libfastcdr-dev")
endif()
if(DIGITUS_WITH_CYCLONEDDS)
  string(APPEND _dev_depends ", cyclonedds-dev")
endif()
set(CPACK_DEBIAN_LIBRARIES_PACKAGE_DEPENDS "${_dev_depends}")
set(CPACK_DEBIAN_LIBRARIES_PACKAGE_SHLIBDEPS OFF)

# Debian policy files per package: copyright and changelog (lintian errors without them).
foreach(_pkg digitus digitus-dev)
  if(_pkg STREQUAL digitus)
    set(_comp nodes)
  else()
    set(_comp libraries)
  endif()
  install(FILES ${PROJECT_SOURCE_DIR}/deploy/package/copyright
          DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/doc/${_pkg} COMPONENT ${_comp})
  set(_cl ${PROJECT_BINARY_DIR}/package/${_pkg}/changelog.Debian.gz)
  add_custom_command(OUTPUT ${_cl}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/package/${_pkg}
    COMMAND sh -c "sed 's/@PKG@/${_pkg}/; s/@VERSION@/${PROJECT_VERSION}-1/' '${PROJECT_SOURCE_DIR}/deploy/package/changelog.in' | gzip -n -9 > '${_cl}'"
    DEPENDS ${PROJECT_SOURCE_DIR}/deploy/package/changelog.in VERBATIM)
  add_custom_target(digitus_changelog_${_pkg} ALL DEPENDS ${_cl})
  install(FILES ${_cl} DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/doc/${_pkg} COMPONENT ${_comp})
endforeach()

include(CPack)
