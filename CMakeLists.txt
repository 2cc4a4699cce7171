cmake_minimum_required(VERSION 3.25)
project(granular VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(GRANULAR_NATIVE "Tune for the CPU that builds (the binary must run where it was built)" ON)
option(GRANULAR_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GRANULAR_UNIT_TESTS_ONLY "Build the libraries and the unit tests only (the sanitizer preset: CI time)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
if(GRANULAR_NATIVE AND NOT GRANULAR_SANITIZE)
  add_compile_options(-march=native)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  # Without -march=native (the sanitizer build) the DSMC streams still run ARS on AES-NI, which
  # every x86-64 CPU since 2010 has, so that they are the same bits as the native build's.
  add_compile_options(-maes)
  if(GRANULAR_SANITIZE)
    # The sanitizers then check the AVX2 kernels (pair rows, list scan, kicks' AES-NI lanes),
    # which every x86-64 CPU since 2013 runs; the AVX-512 ones are checked by their bitwise
    # tests against these and the scalar forms.
    add_compile_options(-mavx2 -mfma)
  endif()
endif()
if(GRANULAR_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

option(GRANULAR_LLVM_OPENMP "Run GCC's OpenMP code on LLVM's runtime (libomp-dev) instead of libgomp" ON)

find_package(OpenMP REQUIRED)
find_package(Threads REQUIRED)
# granular_openmp: GCC compiles the pragmas (-fopenmp), and by default LLVM's runtime runs them:
# libomp implements libgomp's entry points. libgomp's barriers make a futex_wake system call at
# every release, even with one thread and none asleep: 1.1 us per barrier on this machine (a VM
# with page-table isolation) against 0.02 us in libomp, and a parallel region on one thread 1.2
# us against 0.1 us. A step runs several regions, so the engine ran 1.12x to 1.43x faster on
# libomp at N = 4000 and 1.05x to 1.31x at N = 32000 (bench/PERFORMANCE_LOG.md, twenty-third
# round). The bits are the same on either. OFF links libgomp, as OpenMP::OpenMP_CXX does.
add_library(granular_openmp INTERFACE)
if(GRANULAR_LLVM_OPENMP)
  find_library(GRANULAR_LIBOMP NAMES omp HINTS /usr/lib/llvm-14/lib)
  if(NOT GRANULAR_LIBOMP)
    message(FATAL_ERROR "GRANULAR_LLVM_OPENMP is ON but LLVM's OpenMP runtime (libomp.so) was not "
                        "found: apt-get install -y libomp-dev, or configure with "
                        "-DGRANULAR_LLVM_OPENMP=OFF to run on GCC's libgomp")
  endif()
  target_compile_options(granular_openmp INTERFACE $<$<COMPILE_LANGUAGE:CXX>:${OpenMP_CXX_FLAGS}>)
  target_link_libraries(granular_openmp INTERFACE ${GRANULAR_LIBOMP} Threads::Threads)
  message(STATUS "OpenMP runtime: ${GRANULAR_LIBOMP}")
else()
  target_link_libraries(granular_openmp INTERFACE OpenMP::OpenMP_CXX)
  message(STATUS "OpenMP runtime: libgomp")
endif()
find_package(SUNDIALS 6.4 REQUIRED COMPONENTS cvode nvecserial)
find_package(Boost 1.74 REQUIRED)
find_package(GSL 2.7 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tomlplusplus 3 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)

add_subdirectory(kinetic)
add_subdirectory(md)
add_subdirectory(validate)  # its estimators have unit tests (test_crossover)
if(NOT GRANULAR_UNIT_TESTS_ONLY)
  add_subdirectory(app)
endif()

include(CTest)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
