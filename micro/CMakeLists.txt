# Bonded DEM and hydrate laws. Eigen only: no deal.II here.
add_library(mhbs_micro STATIC
  hydrate_properties.cpp
  bond_geometry.cpp
  bond_law.cpp
  saturation.cpp
)
target_link_libraries(mhbs_micro PUBLIC mhbs_flags Eigen3::Eigen)
