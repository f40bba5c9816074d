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
# Object libraries, so that the tests can install the very same commands into a CLI::App and
# walk their options (tests/pipelines/numeric_flags_test.cpp): objects are always linked whole,
# so the static registrations are never dropped as a static library's unused members would be.
# plan_commands.cpp (plan, validate, explain) is its own: the planning front links it alone.
file(GLOB EXPLICA_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/commands/*_command*.cpp)
list(REMOVE_ITEM EXPLICA_COMMAND_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/commands/plan_commands.cpp)
# The CoNLL-2000 loader of `explica crf conll2000`, also compiled into the CRF benchmark (tests/bench).
add_library(explica_conll2000 STATIC commands/conll2000_chunking.cpp)
target_link_libraries(explica_conll2000 PUBLIC explica_crf PRIVATE explica_warnings)
add_library(explica_plan_commands OBJECT commands/plan_commands.cpp)
target_link_libraries(explica_plan_commands PUBLIC explica_pipelines explica_stages explica_planner explica_crf
  explica_formats PRIVATE explica_warnings)
add_library(explica_commands OBJECT ${EXPLICA_COMMAND_SOURCES})
target_link_libraries(explica_commands PUBLIC explica_conll2000)
target_link_libraries(explica_commands PUBLIC explica_pipelines explica_stages explica_planner explica_crf
  explica_formats PRIVATE explica_warnings)
# Two executables from main.cpp (issue 32):
#   explica-full  every command: the commands above with the runner, DDS, Slurm, serve, OpenSSL,
#                 SuiteSparse (35 shared libraries: ~15 ms and ~10 MB per process to load them);
#   explica       the planning front, what users run: plan, validate and explain in-process; any
#                 other command it hands to explica-full beside it by execv with the same
#                 arguments (same process id, signals and exit code).  It is linked statically
#                 from the static libraries' files (not their targets, whose usage requirements
#                 would add every shared library of the runner), so it holds only the object files
#                 those three commands reach (the planner, the CRF's tagger, the model reader),
#                 with libstdc++, glibc, zstd and xxhash from Debian's static archives and fmt's
#                 entry points from its headers (front_fmt.cpp).  A planning benchmark's process is
#                 then a planner's, as FF's and Fast Downward's: a small task in 3.5 MB of RSS and
#                 ~1 ms (the dynamic binary: 15.4 MB, 18 ms).  Sanitizers cannot link statically:
#                 the Sanitize build links it dynamically (EXPLICA_STATIC_FRONT=OFF).
add_executable(explica-full main.cpp)
target_compile_definitions(explica-full PRIVATE EXPLICA_VERSION_TEXT="${EXPLICA_WRITER_VERSION}")
target_link_libraries(explica-full PRIVATE explica_commands explica_plan_commands explica_pipelines explica_stages
  explica_planner explica_crf explica_formats explica_warnings)
if(CMAKE_BUILD_TYPE STREQUAL "Sanitize")
  set(explica_static_front_default OFF)
else()
  set(explica_static_front_default ON)
endif()
option(EXPLICA_STATIC_FRONT "link the planning front `explica` statically" ${explica_static_front_default})
find_library(EXPLICA_ZSTD_ARCHIVE NAMES libzstd.a REQUIRED)
find_library(EXPLICA_XXHASH_ARCHIVE NAMES libxxhash.a REQUIRED)
# main.cpp and front_fmt.cpp compiled with the libraries' usage requirements (include folders,
# definitions), which an object library does not pass on to the link.
add_library(explica_front_objects OBJECT main.cpp front_fmt.cpp)
target_compile_definitions(explica_front_objects PRIVATE EXPLICA_VERSION_TEXT="${EXPLICA_WRITER_VERSION}"
  EXPLICA_PLANNING_FRONT=1)
target_link_libraries(explica_front_objects PRIVATE explica_pipelines explica_warnings)
add_executable(explica $<TARGET_OBJECTS:explica_front_objects> $<TARGET_OBJECTS:explica_plan_commands>)
target_link_libraries(explica PRIVATE
  -Wl,--start-group $<TARGET_FILE:explica_pipelines> $<TARGET_FILE:explica_stages> $<TARGET_FILE:explica_crf>
  $<TARGET_FILE:explica_planner> $<TARGET_FILE:explica_formats> -Wl,--end-group
  ${EXPLICA_ZSTD_ARCHIVE} ${EXPLICA_XXHASH_ARCHIVE} Threads::Threads)
if(EXPLICA_STATIC_FRONT)
  target_link_options(explica PRIVATE -static)
else()
  target_link_options(explica PRIVATE -Wl,--as-needed)
endif()
add_dependencies(explica explica-full explica_pipelines explica_stages explica_crf explica_planner explica_formats)
# Both land at the top of the build tree: build/explica, build/explica-full.
set_target_properties(explica explica-full PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
add_subdirectory(dds)
target_link_libraries(explica_pipelines PUBLIC explica_dds)
# distributed/  run --distributed (coordinator StepExecutor) and explica worker, over DDS
add_subdirectory(distributed)
target_link_libraries(explica_commands PUBLIC explica_distributed)
target_link_libraries(explica-full PRIVATE explica_distributed)
# slurm/  run --slurm (coordinator StepExecutor: sbatch/squeue/scancel) and explica slurm-task
add_subdirectory(slurm)
target_link_libraries(explica_commands PUBLIC explica_slurm)
# python/  the Python module explica (pybind11), in build/python; only when pybind11 is found
if(EXPLICA_BUILD_PYTHON)
  add_subdirectory(python)
endif()
