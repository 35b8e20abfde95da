list(APPEND XG_CORE_SOURCES search/search.cpp search/hold.cpp search/predictor.cpp search/scene_net_io.cpp)
