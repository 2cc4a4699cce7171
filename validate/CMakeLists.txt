add_library(granular_validate run_data.cpp fits.cpp diffusion_fit.cpp laws.cpp laws_cooling.cpp laws_heated.cpp laws_scaling.cpp report.cpp figures.cpp plot.cpp)
target_include_directories(granular_validate PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(granular_validate PUBLIC granular_md granular_kinetic GSL::gsl nlohmann_json::nlohmann_json fmt::fmt)
