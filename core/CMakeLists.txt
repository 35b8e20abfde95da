# xg_core: no Lua, no windowing. One library; subfolders are its areas.
add_library(xg_core STATIC
  common/bitmap.cpp
  io/atomic_file.cpp
  io/image_io.cpp
  gripper/spec.cpp
  gripper/gripper.cpp
  gripper/spec_gripper.cpp
  gripper/atlas.cpp
  gripper/urdf_gripper.cpp
  gripper/mesh.cpp
  render/gl_context.cpp
  render/slab_renderer.cpp
)
target_include_directories(xg_core PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(xg_core PUBLIC Eigen3::Eigen ${OpenCV_LIBS} OpenMP::OpenMP_CXX
  PRIVATE assimp::assimp urdfdom::urdfdom_model console_bridge PkgConfig::OSMESA)
