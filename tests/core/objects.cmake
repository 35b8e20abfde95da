# Tests for core/objects/ (paths relative to tests/).
list(APPEND XG_CORE_TESTS
  core/objects/test_primitives.cpp
  core/objects/test_families.cpp
  core/objects/test_split.cpp
  core/objects/test_hull.cpp
  core/objects/test_rest_pose.cpp
  core/objects/test_mesh_export.cpp
  core/objects/test_user_mesh.cpp
)
