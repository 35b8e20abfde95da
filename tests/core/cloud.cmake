# Tests of core/cloud (point clouds, PCD/PLY, support plane, reprojection, segmentation) and of
# the frame-to-scene pipeline on it (core/scene/from_camera.cpp, listed in core/cloud.cmake).
list(APPEND XG_CORE_TESTS
  core/cloud/test_cloud.cpp
  core/cloud/test_frame_labels.cpp
  core/cloud/test_pose_levelling.cpp
  core/scene/test_from_camera.cpp
)
