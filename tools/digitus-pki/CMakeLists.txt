# digitus-pki: DDS Security credentials of a manifest, over the openssl command
# (docs/security.md). Reads manifests with digitus-launch's parser; libcrypto only hashes
# certificate subjects (the GUID prefix the vendors derive from them).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
add_executable(digitus-pki main.cpp)
target_link_libraries(digitus-pki PRIVATE digitus::launch CLI11::CLI11 OpenSSL::Crypto
                      digitus::warnings)
target_compile_definitions(digitus-pki PRIVATE
  DIGITUS_PKI_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DIGITUS_PKI_BUILD_DIR="${PROJECT_BINARY_DIR}")
install(TARGETS digitus-pki)
