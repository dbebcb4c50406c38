# The `mhbs` program: thin command-line front end.
# deal_ii_setup_target() uses the plain target_link_libraries signature, so deal.II
# targets here do too.
add_library(mhbs_app STATIC
  output_directory.cpp
  command_laws.cpp
  command_biaxial.cpp
  command_wellbore.cpp
  command_compare.cpp
  command_fit.cpp
  command_campaign.cpp
  command_calibrate.cpp
  command_validate.cpp
  checkpoint.cpp
)
target_link_libraries(mhbs_app mhbs_macro mhbs_fit mhbs_micro nlohmann_json::nlohmann_json MPI::MPI_C)
target_include_directories(mhbs_app PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(mhbs_app PRIVATE MHBS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
deal_ii_setup_target(mhbs_app)

add_executable(mhbs main.cpp)
target_link_libraries(mhbs mhbs_app)
deal_ii_setup_target(mhbs)
