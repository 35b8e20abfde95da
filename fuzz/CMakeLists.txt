# Fuzz harnesses, one per parser of ours (docs/hostile-input.md, "Fuzzing and sanitisers").
# XGRASP_FUZZ (clang, build-fuzz/): fuzz_<target>, a libFuzzer binary, run by scripts/fuzz.
# Otherwise: fuzz_<target>_replay runs the harness over fuzz/seeds/<target>/ and every input kept
# in fuzz/regressions/<target>/, as the ctest test fuzz.<target> (label fuzz).
set(XG_FUZZ_TARGETS gripper_spec urdf cloud_header ply_mesh jacquard cornell intrinsics
  model_json folded_net labels atlas dataset scene lua_json lua_bindings)
# The library each harness reaches (default xg_core).
set(XG_FUZZ_LIB_gripper_spec xg_gripper_loader)
set(XG_FUZZ_LIB_urdf xg_gripper_loader)
set(XG_FUZZ_LIB_lua_json xg_scripting)
set(XG_FUZZ_LIB_lua_bindings xg_scripting)
set(XG_FUZZ_LIB_model_json xg_model)
set(XG_FUZZ_LIB_folded_net xg_infer)

# Fixtures that seed a target besides fuzz/seeds/<target>/ (fuzz/fixtures.txt).
file(STRINGS fixtures.txt XG_FUZZ_FIXTURE_LINES REGEX "^[a-z_]+ ")
foreach(line ${XG_FUZZ_FIXTURE_LINES})
  string(REGEX MATCH "^([a-z_]+) (.+)$" _ "${line}")
  file(GLOB files ${PROJECT_SOURCE_DIR}/${CMAKE_MATCH_2})
  list(APPEND XG_FUZZ_FIXTURES_${CMAKE_MATCH_1} ${files})
endforeach()

# LibTorch's headers do not compile with clang 14 and libstdc++ 12 in C++20 mode (std::vector of
# the then incomplete c10::IValue); the model library's sources need only C++17.
if(XGRASP_FUZZ)
  set_target_properties(xg_model PROPERTIES CXX_STANDARD 17)
endif()

foreach(target ${XG_FUZZ_TARGETS})
  set(lib xg_core)
  if(DEFINED XG_FUZZ_LIB_${target})
    set(lib ${XG_FUZZ_LIB_${target}})
  endif()
  if(XGRASP_FUZZ)
    set(exe fuzz_${target})
    add_executable(${exe} fuzz_${target}.cpp)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  else()
    set(exe fuzz_${target}_replay)
    add_executable(${exe} fuzz_${target}.cpp replay_main.cpp)
    add_test(NAME fuzz.${target} COMMAND ${exe} ${CMAKE_CURRENT_SOURCE_DIR}/seeds/${target}
      ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target} ${XG_FUZZ_FIXTURES_${target}})
    set_tests_properties(fuzz.${target} PROPERTIES LABELS fuzz TIMEOUT 300)
  endif()
  # opencv_imgcodecs: the harnesses write their fixtures with cv::imwrite (core loads the codecs
  # as a plugin, core/common/plugin.h).
  target_link_libraries(${exe} PRIVATE ${lib} opencv_imgcodecs)
  add_dependencies(${exe} xg_core_plugins)
  # The bindings harness reaches every module, the lazily loaded ones too (model, sim, cloud).
  if(target STREQUAL "lua_bindings")
    add_dependencies(${exe} xg_lua_plugins)
  endif()
  target_include_directories(${exe} PRIVATE ${PROJECT_SOURCE_DIR})
endforeach()
add_custom_target(fuzz_all)
if(XGRASP_FUZZ)
  foreach(target ${XG_FUZZ_TARGETS})
    add_dependencies(fuzz_all fuzz_${target})
  endforeach()
endif()
