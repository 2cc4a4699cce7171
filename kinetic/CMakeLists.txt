# Boost 1.74's uBLAS (Rosenbrock4's matrix type) uses std::allocator members removed in C++20,
# so the Odeint adapters build as C++17 in a target of their own.
add_library(granular_odeint STATIC odeint_solvers.cpp)
set_target_properties(granular_odeint PROPERTIES CXX_STANDARD 17)
target_include_directories(granular_odeint PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(granular_odeint PUBLIC Boost::headers)

add_library(granular_kinetic sonine.cpp rng.cpp ars_blocks.cpp batched_rng.cpp cooling_model.cpp cooling_fit.cpp cvode_solver.cpp dry_friction_sde.cpp estimate.cpp dsmc.cpp dsmc_sampling.cpp dsmc_candidates.cpp binary_collision.cpp collision_map.cpp)
target_include_directories(granular_kinetic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${RANDOM123_INCLUDE_DIR})
target_link_libraries(granular_kinetic PUBLIC granular_odeint GSL::gsl SUNDIALS::cvode SUNDIALS::nvecserial granular_openmp)
target_link_libraries(granular_odeint PRIVATE granular_kinetic)
# The scalar and AVX-512 DSMC kernels give the same bits only if neither is contracted behind
# their backs: dsmc_candidates.cpp writes its fused multiply-adds out.
set_source_files_properties(dsmc_candidates.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
