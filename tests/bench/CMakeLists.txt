# Benchmarks print figures and ratios; they are built with the project but never run by ctest.
# Run one with: build/tests/bench/<name> (see each file's header for its arguments).
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(source ${bench_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE explica_pipelines explica_stages explica_planner explica_crf
    explica_formats benchmark::benchmark CLI11::CLI11 fmt::fmt explica_warnings)
  target_compile_definitions(${name} PRIVATE EXPLICA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
# crf_bench reads CoNLL-2000 with the loader of `explica crf conll2000`.
target_link_libraries(crf_bench PRIVATE explica_conll2000)
# planner_bench also times whole `explica plan` processes (start-up included).
target_compile_definitions(planner_bench PRIVATE EXPLICA_BINARY="$<TARGET_FILE:explica>")
add_dependencies(planner_bench explica)
# distributed_bench starts `explica worker` and `explica run --distributed` processes.
target_compile_definitions(distributed_bench PRIVATE EXPLICA_BINARY="$<TARGET_FILE:explica>")
add_dependencies(distributed_bench explica)
# train_bench times whole `explica train` processes (issue 26: CPU s, RSS, thread speed-up).
target_compile_definitions(train_bench PRIVATE EXPLICA_BINARY="$<TARGET_FILE:explica>")
add_dependencies(train_bench explica)
# crfsuite_export: FeatureSequence records as CRFsuite text, to train CRFsuite on the same corpus.
add_executable(crfsuite_export crfsuite_export.cpp)
target_link_libraries(crfsuite_export PRIVATE explica_crf explica_formats CLI11::CLI11 fmt::fmt explica_warnings)
# ff_length_bench runs `explica plan` and FF 2.3 side by side (plan length, issue 32).
target_compile_definitions(ff_length_bench PRIVATE EXPLICA_BINARY="$<TARGET_FILE:explica>")
add_dependencies(ff_length_bench explica)
