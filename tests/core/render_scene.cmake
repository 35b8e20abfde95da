list(APPEND XG_CORE_TESTS core/render/test_scene_renderer.cpp)
