#pragma once
// Private to core/cloud/*.cpp: PCL's io headers with their warnings silenced. Never include this
// from a public header (PCL stays out of xgrasp's API).
#pragma GCC system_header

#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
