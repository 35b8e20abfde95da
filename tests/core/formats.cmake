# Tests of core/formats (RGB-D files, Jacquard, Cornell).
list(APPEND XG_CORE_TESTS
  core/formats/test_rgbd_files.cpp
  core/formats/test_jacquard.cpp
  core/formats/test_cornell.cpp
)
