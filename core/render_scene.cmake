list(APPEND XG_CORE_SOURCES render/scene_renderer.cpp scene/synthetic.cpp)
