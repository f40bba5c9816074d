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
  stage_parameters_fuzz:explica_pipelines
  serve_request_fuzz:explica_pipelines
  versioning_json_fuzz:explica_pipelines
  key_folder_fuzz:explica_pipelines
  tasks_file_fuzz:explica_pipelines
  import_plans_fuzz:explica_stages
  slurm_spec_fuzz:explica_slurm)

if(EXPLICA_FUZZ)
  add_custom_target(fuzzers)
endif()

# Each source is compiled once (an object library) and linked into both TARGET_replay and, with
# EXPLICA_FUZZ, the libFuzzer binary TARGET: the two differ only at link time.  Likewise the one
# replay_main.
add_library(fuzz_replay_main OBJECT replay_main.cpp)
target_link_libraries(fuzz_replay_main PRIVATE explica_warnings)

foreach(entry IN LISTS explica_fuzz_targets)
  string(REPLACE ":" ";" entry "${entry}")
  list(GET entry 0 target)
  list(GET entry 1 library)
  add_library(${target}_input OBJECT ${target}.cpp)
  target_link_libraries(${target}_input PUBLIC ${library} PRIVATE explica_warnings)
  target_include_directories(${target}_input PRIVATE ${PROJECT_SOURCE_DIR})
  add_executable(${target}_replay)
  target_link_libraries(${target}_replay PRIVATE ${target}_input fuzz_replay_main)
  add_test(NAME fuzz_replay.${target}
    COMMAND ${target}_replay ${explica_fuzz_dir}/corpus/${target} ${explica_fuzz_dir}/regressions/${target})
  set_tests_properties(fuzz_replay.${target} PROPERTIES TIMEOUT 300)
  if(EXPLICA_FUZZ)
    add_executable(${target})
    target_link_libraries(${target} PRIVATE ${target}_input)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzzers)
    add_dependencies(fuzzers ${target})
  endif()
endforeach()
