# xg_scripting: the Lua state (sandbox, limits, errors) and the bindings, one wrap file per type.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/state.cpp)
  set(XG_HAVE_STATE ON)
endif()
add_library(xg_scripting STATIC
  runtime.cpp
  $<$<BOOL:${XG_HAVE_STATE}>:state.cpp>
  modules.cpp
  gripper_loader.cpp
  wrap_Image.cpp
  wrap_Gripper.cpp
  wrap_Atlas.cpp
  wrap_fs.cpp
)
target_link_libraries(xg_scripting PUBLIC xg_viz xg_core PkgConfig::LUA PRIVATE PkgConfig::LIBEDIT)
