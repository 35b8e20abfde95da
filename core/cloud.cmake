# core/cloud: point clouds (depth -> cloud, the ground truth of real frames) and, through PCL,
# PCD/PLY io, the support plane and object segmentation; with them scene/from_camera.cpp, the
# frame-to-scene pipeline built on them (camera data -> canonical Scene). The PCL half is the plugin
# libxgrasp_pcl.so (cloud/pcl_api.h), loaded on first use; PCL stays private to it: only its
# sources include PCL (through core/cloud/pcl_*_headers.h), never a public header.
list(APPEND XG_CORE_SOURCES
  cloud/point_cloud.cpp
  cloud/reproject.cpp
  scene/from_camera.cpp
  cloud/pcl_forward.cpp
)
set(XG_PCL_PLUGIN_SOURCES cloud/plane.cpp cloud/segment.cpp cloud/cloud_io.cpp cloud/pcl_plugin.cpp)
# The PCL library files themselves, not PCL's imported targets: those (and ${PCL_LIBRARIES})
# carry VTK, Qt, OpenNI and libusb as interface dependencies, which would add Qt/VTK include dirs
# and definitions to every source. The pcl_*.so files carry their own runtime dependencies.
set(XG_PCL_LIBS)
foreach(component COMMON IO SEGMENTATION SAMPLE_CONSENSUS SEARCH KDTREE FILTERS)
  list(APPEND XG_PCL_LIBS ${PCL_${component}_LIBRARY})
endforeach()
