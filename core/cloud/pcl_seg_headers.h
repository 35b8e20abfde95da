#pragma once
// Private to core/cloud/*.cpp: PCL's RANSAC, kd-tree and clustering headers with their warnings
// silenced. Never include this from a public header (PCL stays out of xgrasp's API).
#pragma GCC system_header

#include <pcl/ModelCoefficients.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>
