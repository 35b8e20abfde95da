# xg_core: no Lua, no windowing. One library; subfolders are its areas. Areas that grow list
# their sources in <area>/sources.cmake (appending to XG_CORE_SOURCES, paths relative to core/).
set(XG_CORE_SOURCES
  common/bitmap.cpp
  common/cpu_load.cpp
  common/jail.cpp
  common/launch_env.cpp
  common/local_ranks.cpp
  common/path_gate.cpp
  io/atomic_file.cpp
  io/image_io.cpp
  gripper/spec.cpp
  gripper/gripper.cpp
  gripper/spec_gripper.cpp
  gripper/atlas.cpp
  gripper/urdf_gripper.cpp
  gripper/mesh.cpp
  gripper/check.cpp
  render/gl_context.cpp
  render/slab_renderer.cpp
  scene/scene.cpp
)
foreach(area cloud objects formats label search render_scene dataset sim)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/${area}.cmake)
  endif()
endforeach()
add_library(xg_core STATIC ${XG_CORE_SOURCES})
target_include_directories(xg_core PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(xg_core PUBLIC Eigen3::Eigen ${OpenCV_LIBS} OpenMP::OpenMP_CXX
  nlohmann_json::nlohmann_json ${XG_CORE_PUBLIC_LIBS}
  PRIVATE assimp::assimp urdfdom::urdfdom_model console_bridge PkgConfig::OSMESA ${XG_CORE_PRIVATE_LIBS})
target_include_directories(xg_core PRIVATE ${XG_CORE_PRIVATE_INCLUDES})
if(XG_CORE_PRIVATE_DEFINITIONS)
  target_compile_definitions(xg_core PRIVATE ${XG_CORE_PRIVATE_DEFINITIONS})
endif()

# xg_model: GPP + AWP (and the GR-ConvNet baseline) in LibTorch, a library of its own so that only what uses the model loads
# libtorch (about a second of start-up). model.h is torch-free; torch stays in model/*.cpp.
add_library(xg_model STATIC model/inputs.cpp model/networks.cpp model/model.cpp model/trainer.cpp
  model/grconvnet.cpp model/model_files.cpp model/scene_net.cpp model/predictor.cpp
  model/distributed.cpp)
target_link_libraries(xg_model PUBLIC xg_core PRIVATE ${TORCH_LIBRARIES} ${GLOO_LIBRARY})
target_include_directories(xg_model PRIVATE ${TORCH_INCLUDE_DIRS} ${GLOO_INCLUDE_DIR})
