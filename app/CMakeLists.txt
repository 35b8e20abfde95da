# The xgrasp executable: subcommands are Lua scripts in scripts/cli over the bindings.
add_executable(xgrasp main.cpp)
target_link_libraries(xgrasp PRIVATE xg_scripting)
find_package(Threads REQUIRED)
target_link_libraries(xgrasp PRIVATE Threads::Threads)  # the hard timeout watchdog
add_dependencies(xgrasp xg_lua_plugins)  # loaded on first use, built with the executable
install(TARGETS xgrasp RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
