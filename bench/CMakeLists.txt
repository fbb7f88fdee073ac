find_package(benchmark REQUIRED)
add_executable(table_bench table_bench.cc)
target_link_libraries(table_bench PRIVATE qocsim_control benchmark::benchmark)
