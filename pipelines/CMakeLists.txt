# The runner library, one sub-folder per capability (dependencies point down: commands → runner →
# catalog/stage_adapters/reports/endpoints → stages, formats):
#   catalog/         what stages exist and the one parameter checker
#   stage_adapters/  one adapter per stage kind: records in, stage call, records out
#   endpoints/       where a stage reads and writes: record files or DDS topics, output folders
#   dds/             record streams over Cyclone DDS
#   runner/          pipeline definitions (TOML), the step-by-step runner, lineage
#   reports/         Markdown reports, CSVs and gnuplot scripts of a pipeline's results
#   security/        DDS Security: key folders (OpenSSL), access documents, secure participants
#   sharding/        how a step is cut into shards, and shard files (for distributed/ and slurm/)
#   distributed/     steps handed to `explica worker` processes over DDS (run --distributed)
#   slurm/           submits the steps of a run as Slurm jobs (run --slurm; explica slurm-task)
#   versioning/      dataset versions: content-addressed cache, stat cache, run cache, history, remote, gc, lock
#   commands/        one file per `explica` command family
#   python/          the Python module `explica` (pybind11), built only when pybind11 is found
#   serve/           the labeling web page (explica serve): HTTP, annotators, journal, plan views
#   errors/          the exit codes and InputError, at the bottom: every room includes it
# serve/: the page's files are compiled into the binary (serve/embed_page.cmake).
file(GLOB EXPLICA_PAGE_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/serve/page/*)
string(REPLACE ";" "|" EXPLICA_PAGE_LIST "${EXPLICA_PAGE_FILES}")
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/serve/page_assets_data.cpp
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/serve/page_assets_data.cpp
          -DINPUTS=${EXPLICA_PAGE_LIST} -P ${CMAKE_CURRENT_SOURCE_DIR}/serve/embed_page.cmake
  DEPENDS ${EXPLICA_PAGE_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/serve/embed_page.cmake
  COMMENT "Embedding the labeling page (pipelines/serve/page)" VERBATIM)
set(EXPLICA_SERVE_SOURCES
  serve/agreement.cpp
  serve/annotators.cpp
  serve/api_requests.cpp
  serve/http_connections.cpp
  serve/http_server.cpp
  serve/label_journal.cpp
  serve/labeling_service.cpp
  serve/plan_order.cpp
  serve/plan_views.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/serve/page_assets_data.cpp)
file(GLOB EXPLICA_ADAPTER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stage_adapters/*.cpp)
add_library(explica_pipelines STATIC
  commands/command_registry.cpp
  endpoints/endpoint.cpp
  endpoints/dds_endpoints.cpp
  catalog/stage_catalog.cpp
  catalog/parameter_spec.cpp
  catalog/environment.cpp
  endpoints/output_paths.cpp
  runner/pipeline_definition.cpp
  runner/pipeline_runner.cpp
  runner/slurm_resources.cpp
  sharding/shard_plan.cpp
  sharding/shard_files.cpp
  reports/reports.cpp
  reports/report_claims.cpp
  reports/report_agreement.cpp
  reports/report_noise.cpp
  reports/report_html.cpp
  reports/report_prediction.cpp
  reports/report_selection.cpp
  versioning/file_hash.cpp
  versioning/stat_cache.cpp
  versioning/object_store.cpp
  versioning/run_cache.cpp
  versioning/history_log.cpp
  versioning/folder_lock.cpp
  versioning/remote.cpp
  versioning/garbage_collection.cpp
  runner/lineage.cpp
  security/key_material.cpp
  security/access_documents.cpp
  security/key_folder.cpp
  security/secure_participant.cpp
  reports/report_model_selection.cpp
  reports/report_label_sets.cpp
  reports/report_label_budget.cpp
  ${EXPLICA_ADAPTER_SOURCES}
  ${EXPLICA_SERVE_SOURCES}
)
target_include_directories(explica_pipelines PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(explica_pipelines PRIVATE EXPLICA_SOURCE_TREE="${PROJECT_SOURCE_DIR}")
# DDS Security: key material with libcrypto; Cyclone's plugins live beside libddsc in Debian's
# private folder, which Cyclone's dlopen does not search, so explica passes their full paths.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_library(EXPLICA_DDS_SECURITY_AUTH dds_security_auth
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian NO_DEFAULT_PATH)
if(NOT EXPLICA_DDS_SECURITY_AUTH)
  message(FATAL_ERROR "Cyclone's DDS Security plugins (libddsc0debian) are missing")
endif()
get_filename_component(EXPLICA_DDS_SECURITY_LIBRARY_DIR ${EXPLICA_DDS_SECURITY_AUTH} DIRECTORY)
target_compile_definitions(explica_pipelines PRIVATE
  EXPLICA_DDS_SECURITY_LIBRARY_DIR="${EXPLICA_DDS_SECURITY_LIBRARY_DIR}")
target_link_libraries(explica_pipelines PRIVATE OpenSSL::Crypto nlohmann_json::nlohmann_json)
target_link_libraries(explica_pipelines PUBLIC explica_stages explica_formats CLI11::CLI11 fmt::fmt
  tomlplusplus::tomlplusplus PkgConfig::HTTPLIB PRIVATE explica_warnings)

# One file per command family; each registers itself (command_registry.hpp), so the list is a glob.
# An object library, so that the tests can install the very same commands into a CLI::App and
# walk their options (tests/pipelines/numeric_flags_test.cpp): objects are always linked whole,
# so the static registrations are never dropped as a static library's unused members would be.
file(GLOB EXPLICA_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/commands/*_command*.cpp)
# The CoNLL-2000 loader of `explica crf conll2000`, also compiled into the CRF benchmark (tests/bench).
add_library(explica_conll2000 STATIC commands/conll2000_chunking.cpp)
target_link_libraries(explica_conll2000 PUBLIC explica_crf PRIVATE explica_warnings)
add_library(explica_commands OBJECT ${EXPLICA_COMMAND_SOURCES})
target_link_libraries(explica_commands PUBLIC explica_conll2000)
target_link_libraries(explica_commands PUBLIC explica_pipelines explica_stages explica_planner explica_crf
  explica_formats PRIVATE explica_warnings)
add_executable(explica main.cpp)
target_compile_definitions(explica PRIVATE EXPLICA_VERSION_TEXT="${EXPLICA_WRITER_VERSION}")
target_link_libraries(explica PRIVATE explica_commands explica_pipelines explica_stages explica_planner explica_crf
  explica_formats explica_warnings)
# The binary lands at the top of the build tree: build/explica.
set_target_properties(explica PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
add_subdirectory(dds)
target_link_libraries(explica_pipelines PUBLIC explica_dds)
# distributed/  run --distributed (coordinator StepExecutor) and explica worker, over DDS
add_subdirectory(distributed)
target_link_libraries(explica_commands PUBLIC explica_distributed)
target_link_libraries(explica PRIVATE explica_distributed)
# slurm/  run --slurm (coordinator StepExecutor: sbatch/squeue/scancel) and explica slurm-task
add_subdirectory(slurm)
target_link_libraries(explica_commands PUBLIC explica_slurm)
# python/  the Python module explica (pybind11), in build/python; only when pybind11 is found
if(EXPLICA_BUILD_PYTHON)
  add_subdirectory(python)
endif()
