# The runner library: endpoints (record files, DDS), stage catalog and adapters, pipeline
# definitions, dataset versioning.
file(GLOB EXPLICA_ADAPTER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stage_adapters/*.cpp)
add_library(explica_pipelines STATIC
  command_registry.cpp
  endpoint.cpp
  stage_catalog.cpp
  parameter_spec.cpp
  output_paths.cpp
  pipeline_definition.cpp
  pipeline_runner.cpp
  reports.cpp
  report_prediction.cpp
  report_selection.cpp
  dds_endpoints.cpp
  ${EXPLICA_ADAPTER_SOURCES}
)
target_include_directories(explica_pipelines PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(explica_pipelines PRIVATE EXPLICA_SOURCE_TREE="${PROJECT_SOURCE_DIR}")
target_link_libraries(explica_pipelines PUBLIC explica_stages explica_formats CLI11::CLI11 fmt::fmt
  tomlplusplus::tomlplusplus PRIVATE explica_warnings)

# One file per command family; each registers itself (command_registry.hpp), so the list is a glob.
file(GLOB EXPLICA_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/commands/*.cpp)
add_executable(explica main.cpp ${EXPLICA_COMMAND_SOURCES})
target_compile_definitions(explica PRIVATE EXPLICA_VERSION_TEXT="${EXPLICA_WRITER_VERSION}")
target_link_libraries(explica PRIVATE explica_pipelines explica_stages explica_planner explica_crf
  explica_formats explica_warnings)
# The binary lands at the top of the build tree: build/explica.
set_target_properties(explica PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
add_subdirectory(dds)
target_link_libraries(explica_pipelines PUBLIC explica_dds)
