# The Debian packages (cmake/DigitusPackage.cmake, docs/deploy.md): package_install (label
# deploy, root) builds them with cpack from this build tree, runs lintian, installs them with
# dpkg, runs the installed digitus-sim, builds tests/package/consumer against the installed
# find_package(digitus), and removes them. cpack installs every target: the build must be
# complete (deploy/test.sh builds the default preset first). RUN_SERIAL: it changes /usr.
add_test(NAME package_install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh)
set_tests_properties(package_install PROPERTIES LABELS deploy TIMEOUT 600 RUN_SERIAL TRUE
  SKIP_RETURN_CODE 77
  ENVIRONMENT "BUILD_DIR=${PROJECT_BINARY_DIR};DIGITUS_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
