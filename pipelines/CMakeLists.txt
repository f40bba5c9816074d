# The runner library, one sub-folder per capability (dependencies point down: commands → runner →
# catalog/stage_adapters/reports/endpoints → stages, formats):
#   catalog/         what stages exist and the one parameter checker
#   stage_adapters/  one adapter per stage kind: records in, stage call, records out
#   endpoints/       where a stage reads and writes: record files or DDS topics
#   dds/             record streams over Cyclone DDS
#   runner/          pipeline definitions (TOML), output paths, the step-by-step runner
#   reports/         Markdown reports, CSVs and gnuplot scripts of a pipeline's results
#   commands/        one file per `explica` command family
file(GLOB EXPLICA_ADAPTER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stage_adapters/*.cpp)
add_library(explica_pipelines STATIC
  commands/command_registry.cpp
  endpoints/endpoint.cpp
  endpoints/dds_endpoints.cpp
  catalog/stage_catalog.cpp
  catalog/parameter_spec.cpp
  runner/output_paths.cpp
  runner/pipeline_definition.cpp
  runner/pipeline_runner.cpp
  reports/reports.cpp
  reports/report_prediction.cpp
  reports/report_selection.cpp
  reports/report_model_selection.cpp
  reports/report_label_sets.cpp
  ${EXPLICA_ADAPTER_SOURCES}
)
target_include_directories(explica_pipelines PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(explica_pipelines PRIVATE EXPLICA_SOURCE_TREE="${PROJECT_SOURCE_DIR}")
target_link_libraries(explica_pipelines PUBLIC explica_stages explica_formats CLI11::CLI11 fmt::fmt
  tomlplusplus::tomlplusplus PRIVATE explica_warnings)

# One file per command family; each registers itself (command_registry.hpp), so the list is a glob.
file(GLOB EXPLICA_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/commands/*_command*.cpp)
add_executable(explica main.cpp ${EXPLICA_COMMAND_SOURCES})
target_compile_definitions(explica PRIVATE EXPLICA_VERSION_TEXT="${EXPLICA_WRITER_VERSION}")
target_link_libraries(explica PRIVATE explica_pipelines explica_stages explica_planner explica_crf
  explica_formats explica_warnings)
# The binary lands at the top of the build tree: build/explica.
set_target_properties(explica PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
add_subdirectory(dds)
target_link_libraries(explica_pipelines PUBLIC explica_dds)
