# Fuzz targets (one LLVMFuzzerTestOneInput per file, *_fuzz.cpp) over each layer's readers.
#
# Always: each target is also linked with replay_main.cpp into TARGET_replay, which runs every
# file of corpus/TARGET and regressions/TARGET once; ctest runs it (fuzz_replay.TARGET) in the
# Release and Sanitize suites, so an input that once crashed keeps being tried.
#
# With EXPLICA_FUZZ=ON (the option and its checks are in the top CMakeLists.txt: clang, build
# type Sanitize, every file compiled with -fsanitize=fuzzer-no-link): TARGET itself, a libFuzzer
# binary (-fsanitize=fuzzer) in fuzzers/.  The `fuzzers` target builds them all.

set(explica_fuzz_dir ${CMAKE_CURRENT_SOURCE_DIR})
set(explica_fuzz_targets
  pddl_fuzz:explica_planner
  plan_fuzz:explica_planner
  record_fuzz:explica_stages
  labels_fuzz:explica_formats
  crfsuite_fuzz:explica_crf
  pipeline_toml_fuzz:explica_pipelines
  stage_parameters_fuzz:explica_pipelines)

if(EXPLICA_FUZZ)
  add_custom_target(fuzzers)
endif()

foreach(entry IN LISTS explica_fuzz_targets)
  string(REPLACE ":" ";" entry "${entry}")
  list(GET entry 0 target)
  list(GET entry 1 library)
  add_executable(${target}_replay ${target}.cpp replay_main.cpp)
  target_link_libraries(${target}_replay PRIVATE ${library} explica_warnings)
  target_include_directories(${target}_replay PRIVATE ${PROJECT_SOURCE_DIR})
  add_test(NAME fuzz_replay.${target}
    COMMAND ${target}_replay ${explica_fuzz_dir}/corpus/${target} ${explica_fuzz_dir}/regressions/${target})
  set_tests_properties(fuzz_replay.${target} PROPERTIES TIMEOUT 300)
  if(EXPLICA_FUZZ)
    add_executable(${target} ${target}.cpp)
    target_link_libraries(${target} PRIVATE ${library} explica_warnings)
    target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzzers)
    add_dependencies(fuzzers ${target})
  endif()
endforeach()
