# The Python module `explica` (pybind11), built from the same libraries as the `explica` binary.
# Layout: build/python/explica/ is a package: __init__.py (the pandas helpers, pure Python, copied
# from explica/) and _explica.<abi>.so (the bindings), so `PYTHONPATH=build/python python3 -c
# "import explica"` works without pip.  cmake/dependencies.cmake decides whether it is built.
set(EXPLICA_PYTHON_PACKAGE ${PROJECT_BINARY_DIR}/python/explica)
# NO_EXTRAS: no LTO and no strip (pybind11's defaults), so linking stays as quick as the binary's.
pybind11_add_module(explica_python MODULE NO_EXTRAS
  module.cpp
  python_json.cpp
  python_arguments.cpp
  records_bindings.cpp
  planning_bindings.cpp
  crf_bindings.cpp)
set_target_properties(explica_python PROPERTIES
  OUTPUT_NAME _explica
  LIBRARY_OUTPUT_DIRECTORY ${EXPLICA_PYTHON_PACKAGE}
  CXX_VISIBILITY_PRESET hidden)
target_compile_definitions(explica_python PRIVATE EXPLICA_VERSION_TEXT="${EXPLICA_WRITER_VERSION}")
target_link_libraries(explica_python PRIVATE explica_pipelines explica_stages explica_planner explica_crf
  explica_formats explica_warnings)
# The pure-Python parts (explica/*.py and its subpackages), copied beside the module.
file(GLOB_RECURSE EXPLICA_PYTHON_SOURCES CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/explica
  ${CMAKE_CURRENT_SOURCE_DIR}/explica/*.py)
foreach(source ${EXPLICA_PYTHON_SOURCES})
  configure_file(explica/${source} ${EXPLICA_PYTHON_PACKAGE}/${source} COPYONLY)
endforeach()
