# Every third-party dependency is found here and nowhere else; cmake/debian-packages.txt lists
# the Debian packages that provide them.
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CycloneDDS REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(fmt REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
# explica serve: cpp-httplib (libcpp-httplib-dev), the compiled library Debian ships.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

# SuiteSparse 5.12 in Debian ships neither a CMake config nor a pkg-config file.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
add_library(SuiteSparse::cholmod INTERFACE IMPORTED)
target_include_directories(SuiteSparse::cholmod INTERFACE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(SuiteSparse::cholmod INTERFACE ${CHOLMOD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})

# Only the tests need these (their packages are marked `tests` in cmake/debian-packages.txt): the
# main job (cmake/bootstrap --main) configures with BUILD_TESTING=OFF and does without them.
if(BUILD_TESTING OR NOT DEFINED BUILD_TESTING)
  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
endif()
