include(GoogleTest)

add_library(granular_test_support INTERFACE)
target_include_directories(granular_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)

# One executable per test file; LABEL picks the tier: unit (each < 1 s), integration (seconds),
# regression (the quick campaign), long and validation (minutes to hours; not in CI).
function(granular_test name label source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE granular_md granular_test_support GTest::gtest_main)
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

granular_test(test_scene unit unit/test_scene.cpp)
target_compile_definitions(test_scene PRIVATE GRANULAR_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
granular_test(test_shell_force unit unit/test_shell_force.cpp)
granular_test(test_neighbor_list unit unit/test_neighbor_list.cpp)
granular_test(test_slab_sweep unit unit/test_slab_sweep.cpp)
granular_test(test_paired_sweep unit unit/test_paired_sweep.cpp)
granular_test(test_skin_choice unit unit/test_skin_choice.cpp)
granular_test(test_thread_choice unit unit/test_thread_choice.cpp)
granular_test(test_heating unit unit/test_heating.cpp)
granular_test(test_heating_group unit unit/test_heating_group.cpp)
granular_test(test_openmp_runtime unit unit/test_openmp_runtime.cpp)
granular_test(test_memory_budget unit unit/test_memory_budget.cpp)
target_compile_definitions(test_openmp_runtime PRIVATE GRANULAR_EXPECT_LIBOMP=$<BOOL:${GRANULAR_LLVM_OPENMP}>)
granular_test(test_checkpoint_arrays unit unit/test_checkpoint_arrays.cpp)
granular_test(test_md_hard_cases unit unit/test_md_hard_cases.cpp)
granular_test(test_cooling_ode unit unit/test_cooling_ode.cpp)
granular_test(test_sonine_estimator unit unit/test_sonine_estimator.cpp)
granular_test(test_correlated_mean unit unit/test_correlated_mean.cpp)
granular_test(test_batched_rng unit unit/test_batched_rng.cpp)
granular_test(test_dsmc_candidates unit unit/test_dsmc_candidates.cpp)
granular_test(test_crossover unit unit/test_crossover.cpp)
granular_test(test_window_means unit unit/test_window_means.cpp)
target_link_libraries(test_window_means PRIVATE granular_validate)
granular_test(test_diffusion_fit unit unit/test_diffusion_fit.cpp)
target_link_libraries(test_diffusion_fit PRIVATE granular_validate)
granular_test(test_correlated_fits unit unit/test_correlated_fits.cpp)
target_link_libraries(test_correlated_fits PRIVATE granular_validate)
target_link_libraries(test_crossover PRIVATE granular_validate)

# The sanitizer preset builds the unit tier only (GRANULAR_UNIT_TESTS_ONLY), to keep CI short.
if(GRANULAR_UNIT_TESTS_ONLY)
  return()
endif()

granular_test(test_md_conservation integration integration/test_md_conservation.cpp)
granular_test(test_md_initial_state integration integration/test_md_initial_state.cpp)
granular_test(test_md_reproducibility integration integration/test_md_reproducibility.cpp)
granular_test(test_dry_friction_sde integration integration/test_dry_friction_sde.cpp)
granular_test(test_dsmc integration integration/test_dsmc.cpp)
granular_test(test_binary_collision integration integration/test_binary_collision.cpp)
granular_test(test_frictional_dsmc integration integration/test_frictional_dsmc.cpp)
target_link_libraries(test_frictional_dsmc PRIVATE granular_validate)
# The laws on synthetic ensembles: each exact-collision k or D they evaluate takes about a second.
granular_test(test_laws integration integration/test_laws.cpp)
target_link_libraries(test_laws PRIVATE granular_validate)
granular_test(test_dense_packings long long/test_dense_packings.cpp)

# The CLI scripts run `granular` on both cores. Beside another test (ctest -j2) the end-to-end
# script took 140 to 167 s instead of 17 s, its two-thread runs waiting on threads that share a
# core; so each claims both cores, and ctest -j2 runs it alone.
add_test(NAME cli.end_to_end COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli.sh $<TARGET_FILE:granular>)
set_tests_properties(cli.end_to_end PROPERTIES LABELS integration TIMEOUT 300 PROCESSORS 2)
# bench md at a size the engine sweeps, for the tables only such a size writes: about 45 s alone
# (its sweep tables took 21 s alone and 140 s beside another test).
add_test(NAME cli.bench_md_sweep COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_bench_md_sweep.sh $<TARGET_FILE:granular>)
set_tests_properties(cli.bench_md_sweep PROPERTIES LABELS integration TIMEOUT 300 PROCESSORS 2)

# The scene parser under libFuzzer: a fixed-seed 20 s pass (longer: tests/fuzz/run_fuzzer.sh 3600).
add_test(NAME fuzz.scene_parser COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzzer.sh 20 ${CMAKE_BINARY_DIR}/fuzz)
set_tests_properties(fuzz.scene_parser PROPERTIES LABELS integration TIMEOUT 300)

# The scientific regression: the quick campaign (frozen seeds, golden early rows, statistical
# laws), from a clean directory every time. `ctest -L regression`.
add_test(NAME regression.quick_campaign
  COMMAND bash -c "rm -rf quick_campaign && $<TARGET_FILE:granular> campaign ${PROJECT_SOURCE_DIR}/data/campaigns/quick.toml -o quick_campaign --jobs 2")
set_tests_properties(regression.quick_campaign PROPERTIES LABELS regression TIMEOUT 900)

# Longer validation campaigns (not run by CI): ctest -L validation. From a clean directory too: a
# run left by an earlier build holds an earlier resolved scene, which the campaign refuses to
# overwrite (it skips only runs of the same scene).
add_test(NAME validation.medium_campaign
  COMMAND bash -c "rm -rf medium_campaign && $<TARGET_FILE:granular> campaign ${PROJECT_SOURCE_DIR}/data/campaigns/medium.toml -o medium_campaign --jobs 2")
set_tests_properties(validation.medium_campaign PROPERTIES LABELS validation TIMEOUT 7200)
