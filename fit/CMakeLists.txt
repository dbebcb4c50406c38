# Macroscopic laws, campaign, fits. No deal.II.
add_library(mhbs_fit STATIC
  macroscopic_laws.cpp
  least_squares.cpp
  law_fits.cpp
  rve_calibration.cpp
  campaign.cpp
  state_parameters.cpp
  validation.cpp
)
target_link_libraries(mhbs_fit PUBLIC mhbs_micro)
