list(APPEND XG_CORE_TESTS core/search/test_search.cpp core/search/test_hold.cpp core/search/test_lift_head.cpp)
