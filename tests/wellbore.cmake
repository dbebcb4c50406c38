# deal.II wellbore: verification against Kirsch and the Mohr-Coulomb cavity.
mhbs_add_test(test_wellbore LABELS integration SOURCES test_wellbore.cpp test_analytic_solutions.cpp mpi_main.cpp
  LIBS mhbs_macro DEALII)

# The program under mpirun: rank-count independence and the failure contract.
mhbs_add_test(test_wellbore_cli LABELS mpi SOURCES test_wellbore_cli.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(test_wellbore_cli PRIVATE MHBS_EXECUTABLE="$<TARGET_FILE:mhbs>")
add_dependencies(test_wellbore_cli mhbs)

# FE²: a DEM RVE at every Gauss point (small case, < 1 min).
mhbs_add_test(test_fem_dem_cli LABELS integration mpi SOURCES test_fem_dem_cli.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(test_fem_dem_cli PRIVATE MHBS_EXECUTABLE="$<TARGET_FILE:mhbs>")
add_dependencies(test_fem_dem_cli mhbs)
# Adaptive surrogate -> DEM wellbore and the FE2 hard cases (issue 10 §4).
mhbs_add_test(test_adaptive_cli LABELS integration SOURCES test_adaptive_cli.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(test_adaptive_cli PRIVATE MHBS_EXECUTABLE="$<TARGET_FILE:mhbs>")
add_dependencies(test_adaptive_cli mhbs)

# Path following (loading/control = closure): bordered Newton, limit point, restart.
mhbs_add_test(test_wellbore_path LABELS integration SOURCES test_wellbore_path.cpp mpi_main.cpp LIBS mhbs_macro DEALII)
