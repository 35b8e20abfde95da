#pragma once
// Point cloud files through PCL io: PCD (ASCII or binary) and PLY (ASCII or binary), chosen by the
// file extension (.pcd / .ply). Points are metres in the file's frame; colour travels as PCL's
// packed rgb/rgba field when the cloud has colours.
#include <string>

#include "core/cloud/point_cloud.h"

namespace xg {

struct CloudFileOptions {
  bool binary = true;  // false: ASCII PCD / PLY
};

// Writes `cloud` (organised grid kept for PCD) atomically: a temporary file in the same folder,
// renamed onto `path`. Throws xg::Error naming the path for an unknown extension, an invalid
// cloud or a failed write.
void save_cloud(const PointCloud& cloud, const std::string& path,
                const CloudFileOptions& options = {});
// Reads a .pcd or .ply file. Organised PCD clouds keep their grid and NaN points; colours are read
// when the file has an rgb or rgba field. Throws xg::Error naming the file when it is missing,
// unreadable or corrupt, lacks x/y/z fields, has no points, or has no finite point.
PointCloud load_cloud(const std::string& path);
// The header check load_cloud runs on the file's bytes before PCL sees them (the kind from the
// extension of `path`): every declared count fits in `text`, and the data is as long as the
// header says. Throws xg::Error naming `path`.
void check_cloud_text(const std::string& path, const std::string& text);

}  // namespace xg
