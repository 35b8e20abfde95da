list(APPEND XG_CORE_TESTS core/label/test_rule.cpp)
