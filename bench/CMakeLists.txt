# Google Benchmark micro-benchmarks of core pieces (the user-facing figures are `xgrasp bench`).
add_executable(xg_bench_atlas bench_atlas.cpp)
target_link_libraries(xg_bench_atlas PRIVATE xg_core benchmark::benchmark)
