add_library(mhbs_constitutive STATIC material_point.cpp linear_elastic.cpp mohr_coulomb.cpp)
target_link_libraries(mhbs_constitutive PUBLIC mhbs_flags Eigen3::Eigen)

# Closed-form references (Kirsch, Mohr-Coulomb cavity), the model registry with its
# parameters and the model factory: no deal.II.
# The HDF5 checkpoint file (micro/hdf5_file.h) comes with mhbs_micro.
add_library(mhbs_macro_core STATIC analytic_solutions.cpp material_factory.cpp material_parameters.cpp
  rve_parameters.cpp state_archive.cpp dem_rve_point.cpp adaptive_point.cpp switch_criterion.cpp rve_calibration.cpp)
target_link_libraries(mhbs_macro_core PUBLIC mhbs_constitutive mhbs_fit mhbs_micro nlohmann_json::nlohmann_json)

# The deal.II wellbore boundary-value problem, one file per job (macro/wellbore/problem.h),
# and the comparison of material variants on it (macro/comparison.h).
add_library(mhbs_macro STATIC
  wellbore/log_polar_mesh.cpp wellbore/loading.cpp wellbore/material_update.cpp wellbore/assembly.cpp
  wellbore/newton.cpp wellbore/postprocess.cpp wellbore/output.cpp wellbore/checkpoint.cpp wellbore/driver.cpp
  comparison.cpp)
target_link_libraries(mhbs_macro mhbs_macro_core MPI::MPI_C)
# The material-update pass is OpenMP-parallel over the Gauss points (optional).
if(TARGET OpenMP::OpenMP_CXX)
  target_link_libraries(mhbs_macro OpenMP::OpenMP_CXX)
endif()
target_include_directories(mhbs_macro PUBLIC ${PROJECT_SOURCE_DIR})
deal_ii_setup_target(mhbs_macro)
