list(APPEND XG_CORE_SOURCES dataset/label_file.cpp dataset/dataset.cpp dataset/shard_runs.cpp)
