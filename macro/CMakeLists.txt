add_library(mhbs_constitutive STATIC linear_elastic.cpp mohr_coulomb.cpp)
target_link_libraries(mhbs_constitutive PUBLIC mhbs_flags Eigen3::Eigen)

# Closed-form references (Kirsch, Mohr-Coulomb cavity), the model factory and the HDF5
# checkpoint file: no deal.II. Debian's parallel hdf5.h includes mpi.h, hence MPI::MPI_C.
add_library(mhbs_macro_core STATIC analytic_solutions.cpp material_factory.cpp hdf5_file.cpp)
target_link_libraries(mhbs_macro_core PUBLIC mhbs_constitutive mhbs_fit mhbs_micro ${HDF5_C_LIBRARIES} MPI::MPI_C)
target_include_directories(mhbs_macro_core PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})

# The deal.II wellbore boundary-value problem: the one heavy translation unit.
add_library(mhbs_macro STATIC wellbore_problem.cpp)
target_link_libraries(mhbs_macro mhbs_macro_core MPI::MPI_C)
target_include_directories(mhbs_macro PUBLIC ${PROJECT_SOURCE_DIR})
deal_ii_setup_target(mhbs_macro)
