# Google Benchmark micro-benchmarks of core pieces (the user-facing figures are `xgrasp bench`).
add_executable(xg_bench bench_atlas.cpp bench_labels.cpp bench_predict.cpp)
target_link_libraries(xg_bench PRIVATE xg_core xg_model benchmark::benchmark)
add_dependencies(xg_bench xg_core_plugins)
# Data-parallel communication cost (docs/cluster.md): starts its own local ranks.
add_executable(xg_bench_allreduce bench_allreduce.cpp)
target_link_libraries(xg_bench_allreduce PRIVATE xg_model ${TORCH_LIBRARIES})
target_include_directories(xg_bench_allreduce PRIVATE ${TORCH_INCLUDE_DIRS})
