list(APPEND XG_CORE_TESTS core/search/test_search.cpp)
