# Tests of core/cloud (point clouds, PCD/PLY, support plane, reprojection, segmentation).
list(APPEND XG_CORE_TESTS
  core/cloud/test_cloud.cpp
  core/cloud/test_frame_labels.cpp
  core/cloud/test_pose_levelling.cpp
)
