include(GoogleTest)

# mhbs_add_test(<name> [DEALII] LABELS <labels...> SOURCES <files...> LIBS <targets...>)
# One executable per topic; every TEST() becomes its own ctest entry with the labels.
function(mhbs_add_test name)
  cmake_parse_arguments(T "DEALII" "" "LABELS;SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  if(T_DEALII)
    # deal.II tests bring their own main() (MPI initialisation).
    target_link_libraries(${name} ${T_LIBS} GTest::gtest)
    deal_ii_setup_target(${name})
  else()
    target_link_libraries(${name} ${T_LIBS} GTest::gtest GTest::gtest_main)
  endif()
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    MHBS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" MHBS_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  # A hung test (e.g. an MPI deadlock) fails after 5 minutes instead of stalling CI.
  gtest_discover_tests(${name} PROPERTIES TIMEOUT 300 DISCOVERY_TIMEOUT 60)
  # The labels are set after discovery, from the discovered list: passed through
  # gtest_discover_tests, a second label became a property name.
  set(labels_file ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake)
  file(WRITE ${labels_file} "foreach(t IN LISTS ${name}_TESTS)\n  set_tests_properties(\"\${t}\" PROPERTIES LABELS \"${T_LABELS}\")\nendforeach()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${labels_file})
endfunction()

mhbs_add_test(test_laws LABELS unit
  SOURCES test_hydrate_properties.cpp test_bond_geometry.cpp test_bond_law.cpp
          test_saturation.cpp test_macroscopic_laws.cpp test_strength_envelope.cpp
  LIBS mhbs_fit mhbs_micro)

mhbs_add_test(test_parameters LABELS unit SOURCES test_parameter_set.cpp test_app_helpers.cpp test_rve_settings.cpp LIBS mhbs_app GTest::gtest_main DEALII)

mhbs_add_test(test_cli LABELS integration SOURCES test_cli.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli PRIVATE MHBS_EXECUTABLE="$<TARGET_FILE:mhbs>")
add_dependencies(test_cli mhbs)

mhbs_add_test(test_output_policy LABELS integration SOURCES test_output_policy.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(test_output_policy PRIVATE MHBS_EXECUTABLE="$<TARGET_FILE:mhbs>")
add_dependencies(test_output_policy mhbs)

# One file per topic; not OPTIONAL, so that a missing file fails the configuration.
include(${CMAKE_CURRENT_SOURCE_DIR}/micro.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/macro.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/wellbore.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/fit.cmake)

# Every source follows .clang-format (scripts/format.sh applies it).
find_program(MHBS_CLANG_FORMAT clang-format REQUIRED)
add_test(NAME format COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/format.sh --check)
set_tests_properties(format PROPERTIES LABELS unit)

# docs/parameters.md is what the program declares (scripts/parameters_doc.py regenerates it).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME parameters_doc
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/parameters_doc.py --check --mhbs $<TARGET_FILE:mhbs>)
set_tests_properties(parameters_doc PROPERTIES LABELS unit)
