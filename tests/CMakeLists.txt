# Tests mirror the sources: one gtest binary per library, plus Lua script tests run by the app.
include(GoogleTest)

add_executable(xg_core_tests
  core/common/test_bitmap.cpp
  core/common/test_cpu_load.cpp
  core/common/test_jail.cpp
  core/common/test_launch_env.cpp
  core/common/test_local_ranks.cpp
  core/common/test_path_gate.cpp
  core/common/test_plugin.cpp
  core/common/test_search_paths.cpp
  core/io/test_json_int.cpp
  core/io/test_atomic_file.cpp
  core/gripper/test_spec_gripper.cpp
  core/gripper/test_atlas.cpp
  core/gripper/test_urdf_gripper.cpp
  core/gripper/test_check.cpp
)
# Areas that grow list their test files in tests/core/<area>.cmake (appending to XG_CORE_TESTS).
foreach(area cloud objects formats label search render_scene dataset sim)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/core/${area}.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/core/${area}.cmake)
  endif()
endforeach()
target_sources(xg_core_tests PRIVATE ${XG_CORE_TESTS})
# The tests that write fixtures with cv::imwrite link the codecs themselves; core loads them as a
# plugin.
target_link_libraries(xg_core_tests PRIVATE xg_core xg_sim opencv_imgcodecs GTest::gtest_main)
add_dependencies(xg_core_tests xg_core_plugins)
target_include_directories(xg_core_tests PRIVATE ${PROJECT_SOURCE_DIR})
gtest_discover_tests(xg_core_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS core)

add_executable(xg_model_tests core/model/test_model.cpp core/model/test_trainer.cpp core/model/test_scene_net.cpp
  core/model/test_aligned_awp.cpp core/model/test_predictor.cpp core/model/test_predictor_views.cpp
  core/model/test_grconvnet.cpp core/model/test_networks.cpp core/infer/test_scene_net_cv.cpp)
# test_networks.cpp reaches the networks themselves, so this target also sees torch.
target_link_libraries(xg_model_tests PRIVATE xg_model xg_infer ${TORCH_LIBRARIES} GTest::gtest_main)
add_dependencies(xg_model_tests xg_core_plugins)
target_include_directories(xg_model_tests PRIVATE ${PROJECT_SOURCE_DIR} ${TORCH_INCLUDE_DIRS})
gtest_discover_tests(xg_model_tests DISCOVERY_TIMEOUT 120 PROPERTIES LABELS model)

add_executable(xg_viz_tests viz/test_atlas_sheet.cpp viz/test_plot_overlay.cpp viz/test_viz_images.cpp
  viz/test_dataset_sheet.cpp)
target_sources(xg_viz_tests PRIVATE viz/test_tsne.cpp viz/test_scatter.cpp)
target_link_libraries(xg_viz_tests PRIVATE xg_viz opencv_imgcodecs GTest::gtest_main)
add_dependencies(xg_viz_tests xg_core_plugins)
gtest_discover_tests(xg_viz_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS viz)

add_executable(xg_loader_tests loader/test_gripper_loader.cpp loader/test_lua_limits.cpp)
target_link_libraries(xg_loader_tests PRIVATE xg_gripper_loader PkgConfig::LUA GTest::gtest_main)
add_dependencies(xg_loader_tests xg_core_plugins)
gtest_discover_tests(xg_loader_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS loader)

add_executable(xg_scripting_tests
  scripting/test_bindings.cpp
  scripting/test_state.cpp
  scripting/test_docs.cpp
)
target_link_libraries(xg_scripting_tests PRIVATE xg_scripting GTest::gtest_main)
add_dependencies(xg_scripting_tests xg_lua_plugins)
gtest_discover_tests(xg_scripting_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS scripting)

# Lua script tests: each tests/lua/test_*.lua runs through the real executable.
file(GLOB XG_LUA_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/lua/test_*.lua)
foreach(script ${XG_LUA_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME lua.${name} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lua/run_one.sh $<TARGET_FILE:xgrasp> ${script})
  set_tests_properties(lua.${name} PROPERTIES LABELS lua TIMEOUT 300)
endforeach()

# Lua state tests: each state_*.lua declares its own flags and expected exit code and output.
file(GLOB XG_LUA_STATE_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/lua/state_*.lua)
foreach(script ${XG_LUA_STATE_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME lua.${name} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lua/run_lua_tests.sh $<TARGET_FILE:xgrasp> ${script})
  set_tests_properties(lua.${name} PROPERTIES LABELS lua TIMEOUT 300)
endforeach()

# `xgrasp eval --real` on the real frames beside the source tree (../shared/real): fails below the
# floors in tests/lua/eval_real_shared.lua; skipped (exit 77) when the folder is absent.
add_test(NAME lua.eval_real_shared COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lua/run_one.sh $<TARGET_FILE:xgrasp>
  ${CMAKE_CURRENT_SOURCE_DIR}/lua/eval_real_shared.lua)
set_tests_properties(lua.eval_real_shared PROPERTIES LABELS lua TIMEOUT 300 SKIP_RETURN_CODE 77
  ENVIRONMENT "XGRASP_REAL_DIR=${PROJECT_SOURCE_DIR}/../shared/real")

# The hostile-input corpus (docs/hostile-input.md): one test per category folder
# tests/corpus/CATEGORY/manifest.tsv, each case run under a 30 s timeout by run_corpus.sh.
file(GLOB XG_CORPUS_MANIFESTS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/*/manifest.tsv)
foreach(manifest ${XG_CORPUS_MANIFESTS})
  get_filename_component(category_dir ${manifest} DIRECTORY)
  get_filename_component(category ${category_dir} NAME)
  add_test(NAME corpus.${category}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/corpus/run_corpus.sh $<TARGET_FILE:xgrasp> ${category})
  set_tests_properties(corpus.${category} PROPERTIES LABELS corpus TIMEOUT 600)
endforeach()

# Every documented binding with hostile arguments, in a PID namespace beside a sentinel process
# (tests/hostile/run_bindings.sh), in and out of the sandbox.
foreach(mode open sandbox)
  add_test(NAME hostile.bindings_${mode}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/hostile/run_bindings.sh $<TARGET_FILE:xgrasp> ${mode})
  set_tests_properties(hostile.bindings_${mode} PROPERTIES LABELS hostile TIMEOUT 700
    SKIP_RETURN_CODE 77)
endforeach()

# Faults lose nothing (tests/faults/run_faults.sh, docs/hostile-input.md "Faults"): every product
# written into a full file system and a read-only folder (mount namespaces: skipped, exit 77,
# where unshare -rm is not available), SIGINT / SIGTERM during dataset, train and eval then the
# rerun, a corrupt atlas cache and truncated weights.
foreach(mode disk_full read_only stop_resume corrupt)
  add_test(NAME faults.${mode} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/faults/run_faults.sh
    $<TARGET_FILE:xgrasp> ${PROJECT_SOURCE_DIR} ${mode})
  set_tests_properties(faults.${mode} PROPERTIES LABELS faults TIMEOUT 600 SKIP_RETURN_CODE 77)
endforeach()

# The install and the Debian package (tests/install/): they install or package the whole build.
add_test(NAME install.prefix COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/test_install.sh
  ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
add_test(NAME install.package COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/test_package.sh
  ${PROJECT_BINARY_DIR})
set_tests_properties(install.prefix install.package PROPERTIES LABELS install TIMEOUT 900
  RESOURCE_LOCK install)

# The C++ API (api/): one binary over the real libraries.
add_executable(xg_api_tests api/test_api.cpp api/test_soak.cpp)
# xgrasp/pcl.h (header-only) is tested with PCL's headers; PCL's point types need no library.
target_link_libraries(xg_api_tests PRIVATE xg_api GTest::gtest_main)
target_include_directories(xg_api_tests SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
add_dependencies(xg_api_tests xg_lua_plugins)
gtest_discover_tests(xg_api_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS api)

# The Python module: tests/python/test_module.py with Debian's python3 over build/python/.
add_test(NAME python.module COMMAND ${XGRASP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_module.py)
set_tests_properties(python.module PROPERTIES LABELS python TIMEOUT 300
  ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python")
# xgrasp.soak, xgrasp.process_usage and bench/soak.py for a second or two each.
add_test(NAME python.soak COMMAND ${XGRASP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_soak.py)
set_tests_properties(python.soak PROPERTIES LABELS python TIMEOUT 300
  ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python")
