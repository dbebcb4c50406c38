cmake_minimum_required(VERSION 3.16)

# deal.II chooses the compiler; pick Release before it can choose DebugRelease.
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Debug or Release" FORCE)
endif()

find_package(deal.II 9.4 REQUIRED HINTS ${DEAL_II_DIR} $ENV{DEAL_II_DIR} /usr/share/cmake/deal.II)
deal_ii_initialize_cached_variables()

project(mhbs VERSION 0.1 LANGUAGES C CXX)

option(MHBS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MHBS_BUILD_BENCH "Build benchmarks in bench/" ON)
option(MHBS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MHBS_NATIVE_DEM "Compile the DEM engine's step loop for this machine's vector units (-march=native)" ON)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(MPI REQUIRED COMPONENTS C CXX)
set(HDF5_PREFER_PARALLEL ON)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenMP COMPONENTS CXX)

# Flags for the deal.II-free libraries (deal.II targets get deal.II's own flags).
add_library(mhbs_flags INTERFACE)
target_compile_options(mhbs_flags INTERFACE -Wall -Wextra $<$<CONFIG:Release>:-O3>)
target_include_directories(mhbs_flags INTERFACE ${PROJECT_SOURCE_DIR})
if(MHBS_SANITIZE)
  target_compile_options(mhbs_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(mhbs_flags INTERFACE -fsanitize=address,undefined)
endif()

add_subdirectory(micro)
add_subdirectory(fit)
add_subdirectory(macro)
add_subdirectory(apps)

if(MHBS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(MHBS_BUILD_BENCH)
  find_package(benchmark QUIET)
  add_subdirectory(bench)
endif()
