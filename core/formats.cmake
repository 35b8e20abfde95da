# core/formats: dataset and capture loaders to Scene / RgbdFrame (Jacquard, Cornell, RGB-D files).
# No PCL here: Cornell goes through core/cloud's plain-type API.
list(APPEND XG_CORE_SOURCES
  formats/format_util.cpp
  formats/dataset_grasp.cpp
  formats/rgbd_files.cpp
  formats/jacquard.cpp
  formats/cornell.cpp
)
