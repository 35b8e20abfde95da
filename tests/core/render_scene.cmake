list(APPEND XG_CORE_TESTS core/render/test_scene_renderer.cpp core/render/test_sensor_realism.cpp core/scene/test_two_views.cpp core/scene/test_grasp_pose.cpp)
