# Google Benchmark micro-benchmarks of core pieces (the user-facing figures are `xgrasp bench`).
add_executable(xg_bench bench_atlas.cpp bench_labels.cpp bench_predict.cpp)
target_link_libraries(xg_bench PRIVATE xg_core xg_model benchmark::benchmark)
