# xg_viz (libxgrasp_viz.so): diagnostic images over core (OpenCV 2D; 3D through core's renderer,
# which loads OSMesa on first use).
add_library(xg_viz SHARED atlas_sheet.cpp dataset_sheet.cpp plot.cpp grasp_overlay.cpp heatmap.cpp
  footprint.cpp score_map.cpp gripper_check.cpp)
# t-SNE of embeddings and its 2D / 3D scatter images.
target_sources(xg_viz PRIVATE tsne.cpp scatter.cpp)
set_target_properties(xg_viz PROPERTIES OUTPUT_NAME xgrasp_viz EXPORT_NAME viz)
target_link_libraries(xg_viz PUBLIC xg_core)
