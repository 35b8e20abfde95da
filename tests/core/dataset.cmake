list(APPEND XG_CORE_TESTS core/dataset/test_label_file.cpp)
