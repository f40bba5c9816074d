# Stages: pure functions from typed record streams to typed record streams (no files, no sockets).
file(GLOB EXPLICA_STAGE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cpp)
add_library(explica_stages STATIC ${EXPLICA_STAGE_SOURCES})
target_include_directories(explica_stages PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(explica_stages PUBLIC explica_planner explica_crf explica_formats PRIVATE explica_warnings)
