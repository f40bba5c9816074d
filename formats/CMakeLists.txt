add_library(explica_formats STATIC
  crc32c.cpp
  content_hash.cpp
  schema.cpp
  record_file_writer.cpp
  record_file_reader.cpp
  record_file_stream.cpp
  record_registry.cpp
  dataset_manifest.cpp
  json_file.cpp
  json_fields.cpp
  json_lines.cpp
  number_text.cpp
  text_file.cpp
  output_files.cpp
  label_files.cpp
  file_glob.cpp
)
target_include_directories(explica_formats PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(explica_formats PRIVATE EXPLICA_WRITER_VERSION="${EXPLICA_WRITER_VERSION}")
target_link_libraries(explica_formats
  PUBLIC nlohmann_json::nlohmann_json
  PRIVATE explica_warnings PkgConfig::ZSTD PkgConfig::XXHASH)
# The reader and writer headers name zstd types.
target_include_directories(explica_formats PUBLIC ${ZSTD_INCLUDE_DIRS})
add_subdirectory(dds)
