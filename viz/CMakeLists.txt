# xg_viz: diagnostic images over core (OpenCV 2D, OSMesa 3D).
add_library(xg_viz STATIC atlas_sheet.cpp dataset_sheet.cpp plot.cpp grasp_overlay.cpp heatmap.cpp
  footprint.cpp score_map.cpp gripper_check.cpp)
# t-SNE of embeddings and its 2D / 3D scatter images.
target_sources(xg_viz PRIVATE tsne.cpp scatter.cpp)
target_link_libraries(xg_viz PUBLIC xg_core)
