include(GoogleTest)

# One test binary per layer: tests/<layer>/*_test.cpp.  ctest lists every test case separately.
# The pipelines layer is two binaries: its DDS tests (dds_*_test.cpp, distributed_*_test.cpp) pick
# random domain ids, so they must not run at the same time as each other, or two may meet on one
# domain and topic: they hold the RESOURCE_LOCK explica_dds.  The rest of the layer (records,
# versioning, serve, interrupted runs, ...) runs in parallel like the other layers; when the lock
# covered the whole layer, a clean ctest -j2 ran its last hundred tests one at a time.
function(explica_test_binary name sources)
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main GTest::gmock explica_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    EXPLICA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    EXPLICA_BINARY="$<TARGET_FILE:explica>")
  add_dependencies(${name} explica)
endfunction()

function(explica_layer_tests layer)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*_test.cpp)
  if(NOT sources)
    return()
  endif()
  if(layer STREQUAL "pipelines")
    set(dds_sources ${sources})
    list(FILTER dds_sources INCLUDE REGEX "/(dds|distributed)_[^/]*_test\\.cpp$")
    list(REMOVE_ITEM sources ${dds_sources})
    explica_test_binary(${layer}_dds_tests "${dds_sources}" ${ARGN})
    gtest_discover_tests(${layer}_dds_tests DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
      PROPERTIES RESOURCE_LOCK explica_dds)
    # The Slurm tests (issue 25) start one two-node cluster for the whole binary, so ctest runs
    # the binary as one test (not one process per case); its own main exits 77 (skipped) with the
    # reason where Slurm or munge cannot start.  It uses DDS and network namespaces: the DDS lock.
    set(slurm_sources ${sources})
    list(FILTER slurm_sources INCLUDE REGEX "/slurm_[^/]*_test\\.cpp$")
    list(REMOVE_ITEM sources ${slurm_sources})
    add_executable(${layer}_slurm_tests ${slurm_sources})
    target_link_libraries(${layer}_slurm_tests PRIVATE ${ARGN} GTest::gtest nlohmann_json::nlohmann_json explica_warnings)
    target_include_directories(${layer}_slurm_tests PRIVATE ${PROJECT_SOURCE_DIR})
    target_compile_definitions(${layer}_slurm_tests PRIVATE
      EXPLICA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" EXPLICA_BINARY="$<TARGET_FILE:explica>")
    add_dependencies(${layer}_slurm_tests explica)
    add_test(NAME ${layer}_slurm COMMAND ${layer}_slurm_tests)
    set_tests_properties(${layer}_slurm PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 1200 RESOURCE_LOCK explica_dds PROCESSORS 2)
  endif()
  explica_test_binary(${layer}_tests "${sources}" ${ARGN})
  gtest_discover_tests(${layer}_tests DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60)
endfunction()

explica_layer_tests(formats explica_formats)
explica_layer_tests(planner explica_planner explica_formats)
explica_layer_tests(crf explica_crf explica_formats)
explica_layer_tests(stages explica_stages explica_planner explica_crf explica_formats)
explica_layer_tests(pipelines explica_commands explica_plan_commands explica_pipelines explica_stages explica_planner explica_crf explica_formats)

# Benchmarks are never run by ctest; the sanitized build of tests/run leaves them out
# (-DEXPLICA_BENCHMARKS=OFF: figures under ASan mean nothing), the Release build compiles them.
option(EXPLICA_BENCHMARKS "build the benchmark programs of tests/bench" ON)
if(EXPLICA_BENCHMARKS)
  add_subdirectory(bench)
endif()
add_subdirectory(fuzz)

# The labeling page in a real browser (tests/browser, issue 12): headless Chromium from Debian
# driven by puppeteer-core (cmake/bootstrap runs `npm ci` there).  Skipped (exit 77) only when
# Chromium cannot start; Release only, since under the sanitizers explica serve is several
# times slower and the ~35 s test would not fit the suite's budget.
find_program(EXPLICA_NODE node)
if(EXPLICA_NODE AND NOT CMAKE_BUILD_TYPE STREQUAL "Sanitize")
  add_test(NAME browser_labeling_page
    COMMAND ${EXPLICA_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/labeling_test.mjs $<TARGET_FILE:explica>
            ${PROJECT_BINARY_DIR}/browser-artifacts)
  set_tests_properties(browser_labeling_page PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180 PROCESSORS 2)
endif()
