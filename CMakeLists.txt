cmake_minimum_required(VERSION 3.22)
project(xgrasp VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
# Shared libraries (libxgrasp_core.so, ...) for the C++ API, the Python module and the plugins
# loaded on first use (core/common/plugin.h).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
# A relocatable install (docs/install.md): <prefix>/lib, not Debian's multiarch folder, and
# binaries that find their libraries relative to themselves.
set(CMAKE_INSTALL_LIBDIR lib CACHE PATH "Libraries, relative to the prefix")
include(GNUInstallDirs)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

add_compile_options(-Wall -Wextra -Wpedantic -Wno-unused-parameter)

# Hostile-input checks (docs/hostile-input.md, "Fuzzing and sanitisers").
# XGRASP_SANITIZE: the whole suite with AddressSanitizer + UndefinedBehaviorSanitizer (build-asan/,
# `scripts/test --sanitize`). XGRASP_FUZZ: clang only; the libraries get libFuzzer's coverage
# instrumentation plus ASan + UBSan and fuzz/ builds one libFuzzer binary per parser (build-fuzz/,
# `scripts/fuzz`).
option(XGRASP_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(XGRASP_FUZZ "Build the libFuzzer harnesses in fuzz/ (clang)" OFF)
if(XGRASP_SANITIZE OR XGRASP_FUZZ)
  set(XGRASP_SANITIZER_FLAGS -fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=all)
  if(XGRASP_FUZZ)
    if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
      message(FATAL_ERROR "XGRASP_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
    endif()
    add_compile_options(-fsanitize=fuzzer-no-link)
  endif()
  add_compile_options(${XGRASP_SANITIZER_FLAGS})
  add_link_options(${XGRASP_SANITIZER_FLAGS})
  # Eigen stops trusting malloc's 16-byte alignment under ASan and offsets its blocks, while
  # Debian's uninstrumented PCL frees Eigen objects with plain free: keep PCL's configuration.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
# XGRASP_TSAN: ThreadSanitizer for the core, search and API tests (build-tsan/,
# `scripts/test --tsan`); the prebuilt LibTorch and Debian's libgomp are not instrumented, their
# internals are suppressed by name in tests/sanitizer/tsan.supp.
option(XGRASP_TSAN "Build with -fsanitize=thread" OFF)
if(XGRASP_TSAN)
  if(XGRASP_SANITIZE OR XGRASP_FUZZ)
    message(FATAL_ERROR "XGRASP_TSAN cannot be combined with XGRASP_SANITIZE or XGRASP_FUZZ")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(NOT XGRASP_SANITIZE AND NOT XGRASP_FUZZ AND NOT XGRASP_TSAN)
  # A library that misses a symbol fails at link time, not when a plugin is first loaded.
  string(APPEND CMAKE_SHARED_LINKER_FLAGS " -Wl,--no-undefined")
  string(APPEND CMAKE_MODULE_LINKER_FLAGS " -Wl,--no-undefined")
endif()
# The decision rule counts bits all the time: use the POPCNT instruction (x86-64-v2: every x86-64
# CPU since about 2009) rather than libgcc's software fallback.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_compile_options(-march=x86-64-v2)
endif()

# Dependencies: Debian packages only.
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs highgui dnn)
find_package(assimp REQUIRED)
find_package(urdfdom REQUIRED)
find_package(OpenMP REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
# Found now so a machine that lacks them fails at configure time; the model (LibTorch) and the
# physics trials (MuJoCo) link them in their own libraries.
find_package(Torch REQUIRED)
# Data-parallel training (core/model/distributed.cpp) uses LibTorch's c10d process groups, whose
# Gloo headers come from Debian's libgloo-dev.
find_path(GLOO_INCLUDE_DIR gloo/algorithm.h REQUIRED)
find_library(GLOO_LIBRARY gloo REQUIRED)
find_package(mujoco REQUIRED)
# PCL: linked by the plugin core/cloud/pcl_plugin.cpp only (core/cloud.cmake); its headers also
# serve tests/api (api/xgrasp/pcl.h).
find_package(PCL 1.10 REQUIRED COMPONENTS common io segmentation sample_consensus search kdtree filters)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(LUA REQUIRED IMPORTED_TARGET lua5.4)
pkg_check_modules(LIBEDIT REQUIRED IMPORTED_TARGET libedit)

set(XGRASP_SOURCE_ROOT ${PROJECT_SOURCE_DIR})
configure_file(core/common/build_info.h.in ${PROJECT_BINARY_DIR}/generated/core/common/build_info.h @ONLY)

add_subdirectory(core)
add_subdirectory(viz)
add_subdirectory(loader)
add_subdirectory(scripting)
add_subdirectory(app)
add_subdirectory(bench)
add_subdirectory(api)
add_subdirectory(python)
# install(), the CMake package and the Debian package (cmake/install.cmake, docs/install.md).
include(cmake/install.cmake)

enable_testing()
add_subdirectory(tests)
# fuzz/: with XGRASP_FUZZ the libFuzzer binaries; in every other build a replay executable per
# harness that runs its seeds and kept regressions as ctest tests (label `fuzz`).
add_subdirectory(fuzz)
