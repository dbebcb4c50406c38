# Constitutive models of macro/ (deal.II-free).
mhbs_add_test(test_mohr_coulomb LABELS unit SOURCES test_mohr_coulomb.cpp LIBS mhbs_constitutive)
