list(APPEND XG_CORE_SOURCES scene/synthetic.cpp)
list(APPEND XG_RENDER_PLUGIN_SOURCES render/scene_renderer.cpp)
