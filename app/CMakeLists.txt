add_executable(granular main.cpp cli_helpers.cpp stop_signal.cpp child_process.cpp run_command.cpp predict_command.cpp sde_command.cpp dsmc_command.cpp bench_command.cpp validate_command.cpp campaign_command.cpp bench_md.cpp bench_md_runs.cpp bench_md_targets.cpp bench_md_ceiling.cpp bench_md_memory.cpp bench_accuracy.cpp bench_kinetic.cpp bench_dsmc.cpp bench_support.cpp)
target_link_libraries(granular PRIVATE granular_validate granular_md granular_kinetic CLI11::CLI11)
set_target_properties(granular PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
