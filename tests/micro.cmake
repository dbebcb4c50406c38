# DEM engine and biaxial test (issue 3).
mhbs_add_test(test_dem_engine LABELS unit SOURCES test_dem_engine.cpp LIBS mhbs_micro)

mhbs_add_test(test_dem_biaxial LABELS integration SOURCES test_dem_biaxial.cpp LIBS mhbs_micro)

mhbs_add_test(test_biaxial_cli LABELS integration SOURCES test_biaxial_cli.cpp
  LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(test_biaxial_cli PRIVATE MHBS_EXECUTABLE="$<TARGET_FILE:mhbs>")
add_dependencies(test_biaxial_cli mhbs)

# Periodic cell and the periodic bonded RVE (material point).
mhbs_add_test(test_rve LABELS unit SOURCES test_rve.cpp LIBS mhbs_micro)

# The RVE as a macro material point (FE² plug-in).
mhbs_add_test(test_dem_rve_point LABELS unit SOURCES test_dem_rve_point.cpp LIBS mhbs_macro_core)

# Renumbering the disks (permute, Morton reordering at rebuilds).
mhbs_add_test(test_dem_order LABELS unit SOURCES test_dem_order.cpp LIBS mhbs_micro)
mhbs_add_test(test_thread_team LABELS unit SOURCES test_thread_team.cpp LIBS mhbs_micro)

# Checksummed, synced files: HDF5 checkpoints and RVE states.
mhbs_add_test(test_durable_file LABELS unit SOURCES test_durable_file.cpp LIBS mhbs_micro)

# Integers stored as integers in state records and HDF5 files.
mhbs_add_test(test_integer_state LABELS unit SOURCES test_integer_state.cpp LIBS mhbs_micro)

# The static RVE increment (rve/increment_solver = static, issue 35).
mhbs_add_test(test_static_increment LABELS unit SOURCES test_static_increment.cpp LIBS mhbs_micro)
