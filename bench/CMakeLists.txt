find_package(benchmark REQUIRED)
add_executable(mpstopo_bench
  bench_kernels.cpp
  bench_solve_3d.cpp
  bench_outputs.cpp
  bench_designs.cpp
  bench_designs_3d.cpp
  bench_scaling.cpp
  bench_solvers.cpp
)
target_include_directories(mpstopo_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(mpstopo_bench PRIVATE MPSTOPO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(mpstopo_bench PRIVATE mpstopo::io mpstopo_reference mpstopo_options benchmark::benchmark_main)
