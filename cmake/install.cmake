# The install (`cmake --install build --prefix P`), the CMake package and the Debian package
# (`cpack -G DEB` in build/). docs/install.md describes the layout:
#   P/bin/xgrasp
#   P/lib/libxgrasp*.so, P/lib/xgrasp/ (plugins loaded on first use)
#   P/lib/cmake/xgrasp/ (xgraspConfig.cmake: xgrasp::xgrasp, xgrasp::core, xgrasp::model, ...)
#   P/lib/python3/dist-packages/xgrasp*.so
#   P/include/xgrasp/ (xgrasp.h, and core/, viz/ for xgrasp::core users)
#   P/share/xgrasp/{scripts,assets,grippers-urdf}
include(CMakePackageConfigHelpers)

set(XGRASP_SHARE ${CMAKE_INSTALL_DATADIR}/xgrasp)

install(TARGETS xg_core xg_viz xg_infer xg_model xg_sim xg_api EXPORT xgraspTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT runtime)
set_target_properties(xg_scripting PROPERTIES EXPORT_NAME lua)
set_target_properties(xg_gripper_loader PROPERTIES EXPORT_NAME gripper_loader)
install(TARGETS xg_scripting xg_gripper_loader EXPORT xgraspTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT runtime)
install(EXPORT xgraspTargets NAMESPACE xgrasp:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/xgrasp
  COMPONENT runtime)
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/xgraspConfig.cmake.in
  ${PROJECT_BINARY_DIR}/xgraspConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/xgrasp)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/xgraspConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/xgraspConfig.cmake ${PROJECT_BINARY_DIR}/xgraspConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/xgrasp COMPONENT runtime)

# Headers: the API's one header, and core's and viz's for xgrasp::core users (their include
# folder is include/xgrasp, so `#include "core/scene/scene.h"` works as in the tree).
install(FILES api/xgrasp/xgrasp.h api/xgrasp/pcl.h api/xgrasp/soak.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/xgrasp COMPONENT runtime)
foreach(dir core viz)
  install(DIRECTORY ${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/xgrasp/${dir} COMPONENT runtime
    FILES_MATCHING PATTERN "*.h")
endforeach()
install(FILES ${PROJECT_BINARY_DIR}/generated/core/common/build_info.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/xgrasp/core/common COMPONENT runtime)

# The Lua commands and libraries (not the developer's shell scripts beside them).
install(DIRECTORY scripts/ DESTINATION ${XGRASP_SHARE}/scripts COMPONENT runtime
  PATTERN "setup" EXCLUDE PATTERN "test" EXCLUDE PATTERN "demo" EXCLUDE PATTERN "fuzz" EXCLUDE)
# Gripper specs, calibration, shipped models. The URDF sidecars name their models beside the
# source tree (../shared/grippers-urdf); installed, the models lie in share/xgrasp/grippers-urdf,
# so the installed sidecars get that path.
install(DIRECTORY assets/ DESTINATION ${XGRASP_SHARE}/assets COMPONENT runtime
  PATTERN "grippers/urdf" EXCLUDE)
file(GLOB XGRASP_SIDECARS ${PROJECT_SOURCE_DIR}/assets/grippers/urdf/*.lua)
set(XGRASP_STAGED_SIDECARS)
foreach(sidecar ${XGRASP_SIDECARS})
  get_filename_component(name ${sidecar} NAME)
  file(READ ${sidecar} text)
  string(REPLACE "../../../../shared/grippers-urdf/" "../../../grippers-urdf/" text "${text}")
  file(WRITE ${PROJECT_BINARY_DIR}/install-staging/urdf/${name} "${text}")
  list(APPEND XGRASP_STAGED_SIDECARS ${PROJECT_BINARY_DIR}/install-staging/urdf/${name})
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${sidecar})
endforeach()
install(FILES ${XGRASP_STAGED_SIDECARS} DESTINATION ${XGRASP_SHARE}/assets/grippers/urdf
  COMPONENT runtime)
set(XGRASP_URDF_MODELS ${PROJECT_SOURCE_DIR}/../shared/grippers-urdf CACHE PATH
  "The URDF models the shipped sidecars use")
if(IS_DIRECTORY ${XGRASP_URDF_MODELS})
  install(DIRECTORY ${XGRASP_URDF_MODELS}/ DESTINATION ${XGRASP_SHARE}/grippers-urdf
    COMPONENT runtime)
else()
  message(WARNING "xgrasp: no URDF models at ${XGRASP_URDF_MODELS}: the install's URDF grippers "
    "will not load (set XGRASP_URDF_MODELS)")
endif()
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)

# The Debian package. Its dependencies are what dpkg-shlibdeps finds the binaries (plugins
# included) link against, plus what the Python module and the CMake package need at run time.
set(CPACK_PACKAGE_NAME xgrasp)
set(CPACK_PACKAGE_VENDOR "xgrasp")
set(CPACK_PACKAGE_CONTACT "xgrasp developers <xgrasp-dev@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Gripper-aware planar grasp detection")
set(CPACK_PACKAGE_DESCRIPTION "xgrasp predicts planar grasps for 2-, 3- and 4-finger grippers \
from RGB-D or point clouds, with a Lua command-line tool, a C++ API (find_package(xgrasp)) and a \
Python module.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# The package's own libraries resolve inside it (RUNPATH $ORIGIN/..).
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS_PRIVATE_DIRS
  ${CMAKE_CURRENT_BINARY_DIR}/_CPack_Packages/Linux/DEB/xgrasp-${PROJECT_VERSION}-Linux/usr/lib)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "python3, python3-numpy")
# What find_package(xgrasp) pulls in for xgrasp::core users (docs/install.md).
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS
  "libeigen3-dev, libopencv-dev, nlohmann-json3-dev, cmake, g++")
set(CPACK_STRIP_FILES ON)  # debug info stays in the build tree
set(CPACK_GENERATOR DEB)
include(CPack)
