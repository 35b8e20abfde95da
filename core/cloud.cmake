# core/cloud: point clouds through PCL (depth -> cloud, PCD/PLY io, support plane, reprojection
# into the canonical Scene, object segmentation). PCL stays private to xg_core: only
# core/cloud/*.cpp include it (through core/cloud/pcl_*_headers.h), never a public header.
find_package(PCL 1.10 REQUIRED COMPONENTS common io segmentation sample_consensus search kdtree filters)
list(APPEND XG_CORE_SOURCES
  cloud/point_cloud.cpp
  cloud/cloud_io.cpp
  cloud/plane.cpp
  cloud/reproject.cpp
  cloud/segment.cpp
)
# The PCL library files themselves, not PCL's imported targets: those (and ${PCL_LIBRARIES})
# carry VTK, Qt, OpenNI and libusb as interface dependencies, which would add Qt/VTK include dirs
# and definitions to every xg_core source and, xg_core being static, put them on the link line of
# every executable. The pcl_*.so files carry their own runtime dependencies.
foreach(component COMMON IO SEGMENTATION SAMPLE_CONSENSUS SEARCH KDTREE FILTERS)
  list(APPEND XG_CORE_PRIVATE_LIBS ${PCL_${component}_LIBRARY})
endforeach()
list(APPEND XG_CORE_PRIVATE_INCLUDES ${PCL_INCLUDE_DIRS})
list(APPEND XG_CORE_PRIVATE_DEFINITIONS ${PCL_DEFINITIONS})
