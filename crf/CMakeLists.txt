# The linear-chain CRF library: data model, features, inference, training, models, evaluation.
file(GLOB EXPLICA_CRF_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cpp)
add_library(explica_crf STATIC ${EXPLICA_CRF_SOURCES})
target_include_directories(explica_crf PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(explica_crf PUBLIC explica_formats Eigen3::Eigen SuiteSparse::cholmod Threads::Threads
  PRIVATE explica_warnings fmt::fmt PkgConfig::XXHASH)
# The forward-backward and scoring loops are short dense loops over labels; -O3 lets GCC
# vectorise them (Release only, so Sanitize and Debug builds keep their flags).
set_source_files_properties(chain_inference.cpp chain_objective.cpp state_kernels.cpp chain_hessian.cpp quasi_newton.cpp
  PROPERTIES COMPILE_OPTIONS $<$<CONFIG:Release>:-O3>)
# Forward-backward's AVX-512 version (chain_inference.cpp) would otherwise let GCC fuse products
# and sums into FMA: another rounding, other model bytes.  (Replaces the line above for this file.)
set_source_files_properties(chain_inference.cpp PROPERTIES COMPILE_OPTIONS "$<$<CONFIG:Release>:-O3>;-ffp-contract=off")
