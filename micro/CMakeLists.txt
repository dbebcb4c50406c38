# Bonded DEM and hydrate laws. Eigen only: no deal.II here.
add_library(mhbs_micro STATIC
  hydrate_properties.cpp
  bond_geometry.cpp
  bond_law.cpp
  saturation.cpp
  dem/system.cpp
  dem/sample.cpp
  dem/vtk.cpp
  biaxial_test.cpp
)
target_link_libraries(mhbs_micro PUBLIC mhbs_flags Eigen3::Eigen)
# OpenMP is optional: the force loops are parallel when it is there, and their
# results do not depend on the thread count either way.
if(TARGET OpenMP::OpenMP_CXX)
  target_link_libraries(mhbs_micro PUBLIC OpenMP::OpenMP_CXX)
endif()
