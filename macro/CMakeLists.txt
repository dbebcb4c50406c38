add_library(mhbs_constitutive STATIC linear_elastic.cpp mohr_coulomb.cpp)
target_link_libraries(mhbs_constitutive PUBLIC mhbs_flags Eigen3::Eigen)

# deal.II macro problem: constitutive interface, surrogate, wellbore BVP.
set(MHBS_MACRO_SOURCES
)
if(MHBS_MACRO_SOURCES)
  add_library(mhbs_macro STATIC ${MHBS_MACRO_SOURCES})
  target_link_libraries(mhbs_macro mhbs_fit mhbs_micro MPI::MPI_C)
  target_include_directories(mhbs_macro PUBLIC ${PROJECT_SOURCE_DIR})
  deal_ii_setup_target(mhbs_macro)
endif()
