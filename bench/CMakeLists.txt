# Benchmarks: never part of the test suite.

# End-to-end DEM throughput (plain timing executable, no Google Benchmark needed).
add_executable(dem_throughput dem_throughput.cpp)
target_link_libraries(dem_throughput mhbs_micro)

# Periodic RVE: cost of one strain increment and one probed tangent.
add_executable(rve_increment rve_increment.cpp)
target_link_libraries(rve_increment mhbs_micro)

# Periodic RVE: error of a strain path against a converged reference vs cost
# per increment, for the accuracy settings (issue 9 §1).
add_executable(rve_accuracy rve_accuracy.cpp)
target_link_libraries(rve_accuracy mhbs_micro)

# Periodic RVE: scatter of the tangent and of the biaxial peak between seeds and
# with size (mixed-control increments, σ3' held).
add_executable(rve_scatter rve_scatter.cpp)
target_link_libraries(rve_scatter mhbs_micro)
