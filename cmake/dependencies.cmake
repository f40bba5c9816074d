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

# Python module (pipelines/python): pybind11-dev and python3-dev, optional.  Without them (or in
# the sanitized build, whose ASan runtime a stock python3 cannot load) the module is left out and
# everything else builds as before; EXPLICA_PYTHON=OFF leaves it out on purpose.
option(EXPLICA_PYTHON "build the Python module explica (pipelines/python) when pybind11 is found" ON)
if(EXPLICA_PYTHON AND NOT CMAKE_BUILD_TYPE STREQUAL "Sanitize")
  # Debian's interpreter (the one python3-numpy, -pandas and -pytest are for) even when another
  # python3 comes first on PATH; -DPython3_EXECUTABLE=... chooses another.
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
  if(Python3_FOUND)
    set(PYBIND11_FINDPYTHON ON)
    find_package(pybind11 CONFIG QUIET)
  endif()
endif()
if(EXPLICA_PYTHON AND pybind11_FOUND AND Python3_FOUND AND NOT CMAKE_BUILD_TYPE STREQUAL "Sanitize")
  set(EXPLICA_BUILD_PYTHON ON)
  message(STATUS "explica: building the Python module (pybind11 ${pybind11_VERSION}, Python ${Python3_VERSION}) in ${PROJECT_BINARY_DIR}/python")
else()
  set(EXPLICA_BUILD_PYTHON OFF)
  message(STATUS "explica: not building the Python module (needs pybind11-dev and python3-dev; never in Sanitize)")
endif()
