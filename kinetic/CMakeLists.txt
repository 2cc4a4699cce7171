add_library(granular_kinetic sonine.cpp rng.cpp)
target_include_directories(granular_kinetic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${RANDOM123_INCLUDE_DIR})
