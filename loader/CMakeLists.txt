# xg_gripper_loader (libxgrasp_gripper_loader.so): gripper files (Lua specs and URDF sidecars)
# evaluated in a sandboxed Lua state, and the limits every Lua state of xgrasp runs under. Core and
# Lua only: the scripting state and the C++ API both link it.
add_library(xg_gripper_loader SHARED lua_limits.cpp gripper_loader.cpp)
set_target_properties(xg_gripper_loader PROPERTIES OUTPUT_NAME xgrasp_gripper_loader)
target_link_libraries(xg_gripper_loader PUBLIC xg_core PRIVATE PkgConfig::LUA)
install(TARGETS xg_gripper_loader LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT runtime)
