add_library(granular_scene scene/scene_toml.cpp scene/scene_writer.cpp scene/toml_reader.cpp)
target_include_directories(granular_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/scene)
target_link_libraries(granular_scene PUBLIC tomlplusplus::tomlplusplus fmt::fmt)

add_library(granular_md
  engine/particles.cpp engine/neighbor_list.cpp engine/range_scan.cpp engine/pair_rows_avx512.cpp
  engine/pair_rows_avx2.cpp
  engine/heating.cpp
  engine/engine.cpp engine/swept_step.cpp engine/swept_pair.cpp engine/skin_choice.cpp engine/initial_state.cpp
  io/atomic_file.cpp io/xyz.cpp io/csv_reader.cpp
  observe/csv_table.cpp observe/observers.cpp
  simulation.cpp run_directory.cpp thread_choice.cpp openmp_runtime.cpp memory_budget.cpp)
target_include_directories(granular_md PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/engine
  ${CMAKE_CURRENT_SOURCE_DIR}/io ${CMAKE_CURRENT_SOURCE_DIR}/observe ${CMAKE_CURRENT_SOURCE_DIR} ${RANDOM123_INCLUDE_DIR})
target_link_libraries(granular_md PUBLIC granular_scene granular_kinetic granular_openmp fmt::fmt nlohmann_json::nlohmann_json)
