cmake_minimum_required(VERSION 3.25)
# C is enabled for the C99 code that Cyclone's idlc generates.
project(explica VERSION 0.1.0 LANGUAGES CXX C)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Release, Debug, RelWithDebInfo or Sanitize" FORCE)
endif()

# Sanitize: ASan + UBSan, with optimisation so the test suite stays quick.
set(CMAKE_CXX_FLAGS_SANITIZE "-O1 -g -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all")
set(CMAKE_C_FLAGS_SANITIZE "${CMAKE_CXX_FLAGS_SANITIZE}")
set(CMAKE_EXE_LINKER_FLAGS_SANITIZE "-fsanitize=address,undefined")
set(CMAKE_SHARED_LINKER_FLAGS_SANITIZE "-fsanitize=address,undefined")
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")

# EXPLICA_FUZZ=ON (clang only, build type Sanitize): every file also gets libFuzzer's coverage
# instrumentation (-fsanitize=fuzzer-no-link), so one build serves both the sanitized ctest suite
# and the libFuzzer targets of tests/fuzz (linked with -fsanitize=fuzzer).  This is the build
# `tests/run sanitize` and `tests/run fuzz` make in build-sanitize/: one clang build instead of a
# g++ Sanitize build plus a clang fuzz build.  The instrumentation only counts edges and
# comparisons; what the tests check and which sanitizers run are the same.
option(EXPLICA_FUZZ "build the libFuzzer targets of tests/fuzz (clang, build type Sanitize)" OFF)
if(EXPLICA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "EXPLICA_FUZZ=ON needs clang (libFuzzer); configure with CXX=clang++-14 CC=clang-14")
  endif()
  if(NOT CMAKE_BUILD_TYPE STREQUAL "Sanitize")
    message(FATAL_ERROR "EXPLICA_FUZZ=ON needs CMAKE_BUILD_TYPE=Sanitize: a fuzzer without ASan + UBSan misses most findings")
  endif()
  string(PREPEND CMAKE_CXX_FLAGS_SANITIZE "-fsanitize=fuzzer-no-link ")
  string(PREPEND CMAKE_C_FLAGS_SANITIZE "-fsanitize=fuzzer-no-link ")
endif()

include(cmake/dependencies.cmake)

# Position-independent code always (issue 34): the Python module links the static libraries below
# into one shared object, so their code must be PIC; when only a build that found pybind11 turned
# it on, `tests/run` (which installs pybind11) after `pipelines/run` (which does not) changed every
# compile line and recompiled every object.  Decision: PIC for every build, so both README
# commands share one set of objects; -fno-semantic-interposition keeps GCC inlining and calling
# the libraries' functions directly, as in a non-PIC executable (Debian's GCC builds PIE anyway).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options($<$<COMPILE_LANGUAGE:CXX,C>:-fno-semantic-interposition>)
endif()

add_library(explica_warnings INTERFACE)
target_compile_options(explica_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wno-missing-field-initializers>)
# The Release build (pipelines/run's and tests/run's, which share build/, and CI's) is warning-free
# and stays so: -Werror there.  On in both commands' builds, since a flag only tests/run set would
# change every compile line and rebuild what pipelines/run built.  The toolchain is Debian 12's
# GCC (README); with another compiler whose new warnings stop a build, configure with
# -DEXPLICA_WERROR=OFF.  Not in the sanitized clang build (its warnings differ; it is not Release).
# With -Werror, GCC's -Wmaybe-uninitialized is off: it depends on what the optimiser inlined, so it
# comes and goes with unrelated changes, and its false positives on std::optional (GCC bug 80635:
# slurm_executor.cpp's squeue_failing_since, at -O2) stopped a fresh clone's first build at its
# last steps.  -Wuninitialized (-Wall), which needs no guess, stays an error.
option(EXPLICA_WERROR "Release builds: turn warnings of explica's own code into errors" ON)
if(EXPLICA_WERROR AND CMAKE_BUILD_TYPE STREQUAL "Release")
  target_compile_options(explica_warnings INTERFACE
    $<$<COMPILE_LANGUAGE:CXX>:-Werror $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>>)
endif()

# The version every writer stamps into its record files (never a timestamp: same inputs, same bytes).
set(EXPLICA_WRITER_VERSION "explica ${PROJECT_VERSION}")

# Layers, lowest first; dependencies point one way: pipelines -> stages -> planner, crf, formats.
add_subdirectory(formats)
add_subdirectory(planner)
add_subdirectory(crf)
add_subdirectory(stages)
add_subdirectory(pipelines)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
