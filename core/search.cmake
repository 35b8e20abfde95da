list(APPEND XG_CORE_SOURCES search/search.cpp search/hold.cpp)
