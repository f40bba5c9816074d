# The planner library: PDDL front end, grounding, heuristics, search, plan validation.
file(GLOB EXPLICA_PLANNER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cpp)
add_library(explica_planner STATIC ${EXPLICA_PLANNER_SOURCES})
target_include_directories(explica_planner PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(explica_planner PUBLIC Threads::Threads PRIVATE explica_formats explica_warnings PkgConfig::XXHASH)
