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

include(cmake/dependencies.cmake)

add_library(explica_warnings INTERFACE)
target_compile_options(explica_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wno-missing-field-initializers>)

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
