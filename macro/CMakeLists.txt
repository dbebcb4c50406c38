add_library(mhbs_constitutive STATIC linear_elastic.cpp mohr_coulomb.cpp)
target_link_libraries(mhbs_constitutive PUBLIC mhbs_flags Eigen3::Eigen)

# Closed-form references (Kirsch, Mohr-Coulomb cavity) and the model factory: no deal.II.
# The HDF5 checkpoint file (micro/hdf5_file.h) comes with mhbs_micro.
add_library(mhbs_macro_core STATIC analytic_solutions.cpp material_factory.cpp dem_rve_point.cpp)
target_link_libraries(mhbs_macro_core PUBLIC mhbs_constitutive mhbs_fit mhbs_micro)

# The deal.II wellbore boundary-value problem: the one heavy translation unit.
add_library(mhbs_macro STATIC wellbore_problem.cpp)
target_link_libraries(mhbs_macro mhbs_macro_core MPI::MPI_C)
target_include_directories(mhbs_macro PUBLIC ${PROJECT_SOURCE_DIR})
deal_ii_setup_target(mhbs_macro)
