list(APPEND XG_CORE_TESTS core/dataset/test_label_file.cpp core/dataset/test_dataset.cpp
  core/dataset/test_shard_runs.cpp)
