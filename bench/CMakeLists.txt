# Benchmarks (not tests): bench/run_benchmarks.sh builds and prints the figures.
add_executable(ftc-bench-sim sim_bench.cc)
target_link_libraries(ftc-bench-sim PRIVATE ftc_core)
ftc_warnings(ftc-bench-sim)
if(FTC_WITH_DDS)
  add_executable(ftc-bench-ring ring_bench.cc)
  target_link_libraries(ftc-bench-ring PRIVATE ftc_dds)
  ftc_warnings(ftc-bench-ring)
endif()
