list(APPEND XG_CORE_SOURCES label/rule.cpp label/labeler.cpp)
