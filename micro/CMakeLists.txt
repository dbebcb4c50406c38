# Bonded DEM and hydrate laws. Eigen (and HDF5 for state files) only: no deal.II here.
add_library(mhbs_micro STATIC
  input_text.cpp
  parameter_set.cpp
  hydrate_properties.cpp
  bond_geometry.cpp
  bond_law.cpp
  saturation.cpp
  interrupt.cpp
  dem/system.cpp
  dem/thread_team.cpp
  dem/thread_schedule.cpp
  dem/neighbour_list.cpp
  dem/forces.cpp
  dem/integrator.cpp
  dem/diagnostics.cpp
  dem/sample.cpp
  dem/vtk.cpp
  consolidation.cpp
  bonding.cpp
  bonded_sample.cpp
  biaxial_test.cpp
  biaxial_series.cpp
  strength_envelope.cpp
  flat_state.cpp
  durable_file.cpp
  hdf5_file.cpp
  rve.cpp
  static_increment.cpp
)
# The step loop (kick, drift, pair and bond laws, neighbour search) for this
# machine's vector width: the kick and drift vectorise four or eight wide
# instead of not at all. Only these files, which include neither Eigen nor
# deal.II (their fixed-size types change layout with the vector width), and
# without contracting a*b + c into FMAs, so the results are bitwise those of
# the portable build (IEEE add, multiply, divide, sqrt are exact at any width).
if(MHBS_NATIVE_DEM)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag("-march=native" MHBS_HAS_MARCH_NATIVE)
  if(MHBS_HAS_MARCH_NATIVE)
    set_source_files_properties(bond_law.cpp dem/system.cpp dem/neighbour_list.cpp dem/forces.cpp
      dem/integrator.cpp dem/diagnostics.cpp PROPERTIES COMPILE_OPTIONS "-march=native;-ffp-contract=off")
  endif()
endif()
# HDF5 state files (RVE, wellbore checkpoints). Debian's parallel hdf5.h includes mpi.h, hence MPI::MPI_C.
target_link_libraries(mhbs_micro PUBLIC mhbs_flags Eigen3::Eigen ${HDF5_C_LIBRARIES} MPI::MPI_C)
target_include_directories(mhbs_micro PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
# The engine's threads are its own (std::thread, dem/thread_team.h); OpenMP is
# optional and only vectorises its `omp simd` loops (the results are the same
# bits either way). The team's workers are std::threads.
find_package(Threads REQUIRED)
target_link_libraries(mhbs_micro PUBLIC Threads::Threads)
if(TARGET OpenMP::OpenMP_CXX)
  target_link_libraries(mhbs_micro PUBLIC OpenMP::OpenMP_CXX)
endif()
