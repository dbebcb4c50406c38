# Least squares and the fits of the macroscopic laws.
mhbs_add_test(test_fit LABELS unit SOURCES test_fit.cpp test_rve_calibration.cpp test_campaign_plan.cpp test_validation.cpp LIBS mhbs_fit)
mhbs_add_test(test_fit_cli LABELS integration SOURCES test_fit_cli.cpp LIBS mhbs_fit nlohmann_json::nlohmann_json)
target_compile_definitions(test_fit_cli PRIVATE MHBS_EXECUTABLE="$<TARGET_FILE:mhbs>")
add_dependencies(test_fit_cli mhbs)
# `mhbs calibrate`: the surrogate fitted to a small FE² RVE, read back by `mhbs wellbore`.
mhbs_add_test(test_calibrate_cli LABELS integration SOURCES test_calibrate_cli.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(test_calibrate_cli PRIVATE MHBS_EXECUTABLE="$<TARGET_FILE:mhbs>")
add_dependencies(test_calibrate_cli mhbs)
# `mhbs validate`: a tiny validation end to end, --resume, bad input.
mhbs_add_test(test_validate_cli LABELS integration SOURCES test_validate_cli.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(test_validate_cli PRIVATE MHBS_EXECUTABLE="$<TARGET_FILE:mhbs>")
add_dependencies(test_validate_cli mhbs)
