# Object families, user meshes, convex hulls, resting poses and mesh export (core/objects/).
find_library(XG_QHULL_R_LIBRARY qhull_r REQUIRED)
find_path(XG_QHULL_R_INCLUDE libqhull_r/qhull_ra.h REQUIRED)
list(APPEND XG_CORE_SOURCES
  objects/primitives.cpp
  objects/mesh_ops.cpp
  objects/object.cpp
  objects/hull.cpp
  objects/families.cpp
  objects/rest_pose.cpp
  objects/mesh_export.cpp
)
list(APPEND XG_CORE_PRIVATE_LIBS ${XG_QHULL_R_LIBRARY})
