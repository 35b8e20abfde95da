#include "core/cloud/cloud_io.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/cloud/pcl_io_headers.h"
#include "core/common/error.h"

namespace fs = std::filesystem;

namespace xg {

namespace {

enum class Kind { kPcd, kPly };

Kind kind_of(const std::string& path, const std::string& what) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".pcd") return Kind::kPcd;
  if (ext == ".ply") return Kind::kPly;
  fail(what, ": '", path, "' has extension '", ext, "'; expected .pcd or .ply");
}

template <typename PointT>
pcl::PCLPointCloud2 to_blob(const PointCloud& cloud) {
  pcl::PointCloud<PointT> pc;
  pc.width = uint32_t(cloud.width);
  pc.height = uint32_t(cloud.height);
  pc.is_dense = cloud.count_finite() == cloud.size();
  pc.resize(cloud.size());
  pc.width = uint32_t(cloud.width);
  pc.height = uint32_t(cloud.height);
  for (size_t i = 0; i < cloud.size(); ++i) {
    PointT& q = pc[i];
    q.x = cloud.points[i].x();
    q.y = cloud.points[i].y();
    q.z = cloud.points[i].z();
    if constexpr (std::is_same_v<PointT, pcl::PointXYZRGB>) {
      const cv::Vec3b& c = cloud.colors[i];
      q.b = c[0];
      q.g = c[1];
      q.r = c[2];
      q.a = 255;
    }
  }
  pcl::PCLPointCloud2 blob;
  pcl::toPCLPointCloud2(pc, blob);
  return blob;
}

bool has_field(const pcl::PCLPointCloud2& blob, const std::string& name) {
  for (const auto& f : blob.fields)
    if (f.name == name) return true;
  return false;
}

}  // namespace

void save_cloud(const PointCloud& cloud, const std::string& path, const CloudFileOptions& options) {
  const std::string what = "save_cloud";
  const Kind kind = kind_of(path, what);
  cloud.validate(what + " '" + path + "'");
  if (cloud.empty()) fail(what, ": cloud for '", path, "' has no points");
  if (cloud.count_finite() == 0) fail(what, ": cloud for '", path, "' has no finite point");
  // PLY has no grid: write the finite points only (what mesh tools expect).
  PointCloud finite;
  if (kind == Kind::kPly) finite = remove_invalid(cloud);
  const PointCloud& out = kind == Kind::kPly ? finite : cloud;
  pcl::PCLPointCloud2 blob =
      out.has_color() ? to_blob<pcl::PointXYZRGB>(out) : to_blob<pcl::PointXYZ>(out);

  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  int rc = -1;
  try {
    if (kind == Kind::kPcd) {
      pcl::PCDWriter writer;
      rc = options.binary ? writer.writeBinary(tmp, blob) : writer.writeASCII(tmp, blob);
    } else {
      pcl::PLYWriter writer;
      rc = options.binary ? writer.writeBinary(tmp, blob, Eigen::Vector4f::Zero(),
                                               Eigen::Quaternionf::Identity(), false)
                          : writer.writeASCII(tmp, blob, Eigen::Vector4f::Zero(),
                                              Eigen::Quaternionf::Identity(), 8, false);
    }
  } catch (const std::exception& e) {
    std::remove(tmp.c_str());
    fail(what, ": cannot write '", path, "': ", e.what());
  }
  if (rc != 0) {
    std::remove(tmp.c_str());
    fail(what, ": cannot write '", path, "' (PCL writer returned ", rc, ")");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    fail(what, ": cannot rename onto '", path, "': ", ec.message());
  }
}

PointCloud load_cloud(const std::string& path) {
  const std::string what = "load_cloud";
  const Kind kind = kind_of(path, what);
  std::error_code ec;
  if (!fs::exists(path, ec)) fail(what, ": '", path, "' is missing");
  if (fs::is_directory(path, ec)) fail(what, ": '", path, "' is a folder, not a cloud file");
  if (fs::file_size(path, ec) == 0) fail(what, ": '", path, "' is empty (0 bytes)");

  pcl::PCLPointCloud2 blob;
  int rc = -1;
  try {
    if (kind == Kind::kPcd) {
      pcl::PCDReader reader;
      rc = reader.read(path, blob);
    } else {
      pcl::PLYReader reader;
      rc = reader.read(path, blob);
    }
  } catch (const std::exception& e) {
    fail(what, ": '", path, "' is corrupt: ", e.what());
  }
  if (rc < 0) fail(what, ": '", path, "' is corrupt or not a ", kind == Kind::kPcd ? "PCD" : "PLY",
                   " file (PCL reader returned ", rc, ")");
  if (!has_field(blob, "x") || !has_field(blob, "y") || !has_field(blob, "z"))
    fail(what, ": '", path, "' has no x, y, z fields");
  const size_t n = size_t(blob.width) * blob.height;
  if (n == 0) fail(what, ": '", path, "' has no points");
  if (blob.data.size() < n * blob.point_step)
    fail(what, ": '", path, "' is truncated: ", n, " points declared, data for ",
         blob.point_step ? blob.data.size() / blob.point_step : 0);

  PointCloud cloud;
  const bool color = has_field(blob, "rgb") || has_field(blob, "rgba");
  try {
    if (color) {
      pcl::PointCloud<pcl::PointXYZRGB> pc;
      pcl::fromPCLPointCloud2(blob, pc);
      cloud.points.reserve(pc.size());
      cloud.colors.reserve(pc.size());
      for (const auto& q : pc) {
        cloud.points.emplace_back(q.x, q.y, q.z);
        cloud.colors.emplace_back(q.b, q.g, q.r);
      }
      cloud.width = int(pc.width);
      cloud.height = int(pc.height);
    } else {
      pcl::PointCloud<pcl::PointXYZ> pc;
      pcl::fromPCLPointCloud2(blob, pc);
      cloud.points.reserve(pc.size());
      for (const auto& q : pc) cloud.points.emplace_back(q.x, q.y, q.z);
      cloud.width = int(pc.width);
      cloud.height = int(pc.height);
    }
  } catch (const std::exception& e) {
    fail(what, ": '", path, "' is corrupt: ", e.what());
  }
  if (size_t(cloud.width) * size_t(cloud.height) != cloud.size()) {
    cloud.width = int(cloud.size());
    cloud.height = 1;
  }
  if (cloud.empty()) fail(what, ": '", path, "' has no points");
  const size_t finite = cloud.count_finite();
  if (finite == 0)
    fail(what, ": '", path, "' has ", cloud.size(), " points but none is finite (all NaN/inf)");
  return cloud;
}

}  // namespace xg
