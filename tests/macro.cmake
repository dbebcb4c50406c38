# Constitutive models of macro/ (deal.II-free).
mhbs_add_test(test_mohr_coulomb LABELS unit SOURCES test_mohr_coulomb.cpp LIBS mhbs_constitutive)
# The material-point contract: tangent request, status, tagged states, registry, factory, concurrency.
mhbs_add_test(test_material_contract LABELS unit SOURCES test_material_contract.cpp LIBS mhbs_macro_core)
mhbs_add_test(test_adaptive_point LABELS unit SOURCES test_adaptive_point.cpp LIBS mhbs_macro_core)
# The comparison of material variants (mhbs compare) without a mesh run.
mhbs_add_test(test_comparison LABELS unit SOURCES test_comparison.cpp mpi_main.cpp LIBS mhbs_macro DEALII)
