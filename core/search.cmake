list(APPEND XG_CORE_SOURCES search/search.cpp search/hold.cpp search/lift_head.cpp search/predictor.cpp search/scene_net_io.cpp)
