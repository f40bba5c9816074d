# The DDS transport for record streams: DdsRecordSink / DdsRecordSource over Cyclone DDS.
file(GLOB EXPLICA_DDS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(explica_dds STATIC ${EXPLICA_DDS_SOURCES})
target_include_directories(explica_dds PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(explica_dds PRIVATE EXPLICA_DDS_DEFAULT_CONFIG="${EXPLICA_DDS_DEFAULT_CONFIG}")
target_link_libraries(explica_dds PUBLIC explica_formats explica_dds_types CycloneDDS::ddsc
  PRIVATE explica_warnings fmt::fmt)
