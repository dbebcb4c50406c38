# Benchmarks: never part of the test suite.

# End-to-end DEM throughput (plain timing executable, no Google Benchmark needed).
add_executable(dem_throughput dem_throughput.cpp)
target_link_libraries(dem_throughput mhbs_micro)

# Periodic RVE: cost of one strain increment and one probed tangent.
add_executable(rve_increment rve_increment.cpp)
target_link_libraries(rve_increment mhbs_micro)
