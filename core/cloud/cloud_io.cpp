#include "core/cloud/cloud_io.h"
#include "core/cloud/pcl_api.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>
#include <vector>

#include "core/cloud/pcl_io_headers.h"
#include "core/common/error.h"
#include "core/common/jail.h"
#include "core/common/path_gate.h"
#include "core/io/atomic_file.h"

namespace fs = std::filesystem;

namespace xg::pcl_impl {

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

// ---- Header checks before PCL sees a file: PCL's readers crash on some malformed files. ----

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::vector<std::string> tokens(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  for (std::string t; in >> t;) out.push_back(t);
  return out;
}

bool whole(const std::string& t, long long& v, long long lo = 0) {
  char* end = nullptr;
  errno = 0;
  v = std::strtoll(t.c_str(), &end, 10);
  return errno == 0 && end == t.c_str() + t.size() && !t.empty() && v >= lo;
}

// A whole token that reads as a number (PCL reads anything else as 0 or NaN).
bool number(const std::string& t) {
  char* end = nullptr;
  std::strtod(t.c_str(), &end);
  return !t.empty() && end == t.c_str() + t.size();
}

// Next line of `text` from `pos` (without '\n'), advancing pos; false at the end.
bool next_line(const std::string& text, size_t& pos, std::string& line) {
  if (pos >= text.size()) return false;
  size_t end = text.find('\n', pos);
  if (end == std::string::npos) end = text.size();
  line = text.substr(pos, end - pos);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  pos = end + 1;
  return true;
}

void check_pcd(const std::string& path, const std::string& text) {
  const std::string what = "load_cloud: '" + path + "'";
  std::vector<std::string> fields;
  std::vector<long long> sizes, counts;
  std::vector<std::string> types;
  long long width = -1, height = 1, points = -1;
  std::string data;
  size_t pos = 0;
  std::string line;
  int n = 0;
  while (data.empty() && next_line(text, pos, line)) {
    ++n;
    const auto t = tokens(line);
    if (t.empty() || t[0][0] == '#') continue;
    const std::string key = lower(t[0]);
    auto one = [&](long long& v) {
      if (t.size() != 2 || !whole(t[1], v))
        fail(what, " is corrupt: line ", n, ": ", t[0], " needs one whole number");
    };
    if (key == "version" || key == "viewpoint") {
    } else if (key == "fields") {
      fields.assign(t.begin() + 1, t.end());
    } else if (key == "size" || key == "count") {
      auto& dst = key == "size" ? sizes : counts;
      dst.clear();
      for (size_t k = 1; k < t.size(); ++k) {
        long long v = 0;
        if (!whole(t[k], v, 1) || v > 65536)
          fail(what, " is corrupt: line ", n, ": bad ", t[0], " entry '", t[k], "'");
        dst.push_back(v);
      }
    } else if (key == "type") {
      types.assign(t.begin() + 1, t.end());
    } else if (key == "width") {
      one(width);
    } else if (key == "height") {
      one(height);
    } else if (key == "points") {
      one(points);
    } else if (key == "data") {
      if (t.size() != 2) fail(what, " is corrupt: line ", n, ": DATA needs one word");
      data = lower(t[1]);
      if (data != "ascii" && data != "binary" && data != "binary_compressed")
        fail(what, " is corrupt: line ", n, ": unknown DATA '", t[1], "'");
    } else {
      fail(what, " is corrupt or not a PCD file: line ", n, ": unexpected '", t[0], "'");
    }
  }
  if (data.empty()) fail(what, " is corrupt or not a PCD file: no DATA line");
  if (fields.empty()) fail(what, " is corrupt: no FIELDS");
  if (counts.empty()) counts.assign(fields.size(), 1);
  if (sizes.size() != fields.size() || types.size() != fields.size() ||
      counts.size() != fields.size())
    fail(what, " is corrupt: FIELDS, SIZE, TYPE and COUNT disagree (", fields.size(), ", ",
         sizes.size(), ", ", types.size(), ", ", counts.size(), " entries)");
  // Every declared number is bounded by the file's size (a point, a value, takes at least one
  // byte), so the products below cannot wrap around.
  const long long limit = static_cast<long long>(text.size());
  for (size_t k = 0; k < counts.size(); ++k)
    if (counts[k] < 1 || counts[k] > limit)
      fail(what, " is corrupt: field '", fields[k], "' has COUNT ", counts[k], " (the file has ",
           limit, " bytes)");
  for (const auto& [name, v] :
       {std::pair<const char*, long long>{"WIDTH", width}, {"HEIGHT", height}, {"POINTS", points}})
    if (v > limit)
      fail(what, " is corrupt: ", name, " ", v, " is more than the file's ", limit,
           " bytes can hold");
  long long step = 0;
  for (size_t k = 0; k < fields.size(); ++k) {
    const std::string ty = lower(types[k]);
    const long long sz = sizes[k];
    const bool ok = (ty == "f" && (sz == 4 || sz == 8)) ||
                    ((ty == "i" || ty == "u") && (sz == 1 || sz == 2 || sz == 4 || sz == 8));
    if (!ok) fail(what, " is corrupt: field '", fields[k], "' has TYPE ", types[k], " SIZE ", sz);
    step += sz * counts[k];
  }
  for (const char* need : {"x", "y", "z"})
    if (std::find(fields.begin(), fields.end(), need) == fields.end())
      fail(what, " has no x, y, z fields");
  if (width < 0) fail(what, " is corrupt: no WIDTH");
  if (points < 0) points = width * height;
  if (points != width * height)
    fail(what, " is corrupt: POINTS ", points, " != WIDTH x HEIGHT = ", width, " x ", height);
  if (points == 0) fail(what, " has no points");
  const size_t rest = text.size() - std::min(pos, text.size());
  if (data == "binary") {
    if (double(rest) < double(points) * double(step))
      fail(what, " is truncated: ", points, " points of ", step, " bytes need ", points * step,
           " bytes of data, the file has ", rest);
  } else if (data == "binary_compressed") {
    uint32_t sizes2[2] = {0, 0};
    if (rest < 8) fail(what, " is truncated: no compressed block");
    std::memcpy(sizes2, text.data() + pos, 8);
    if (rest - 8 < sizes2[0])
      fail(what, " is truncated: compressed block of ", sizes2[0], " bytes, the file has ",
           rest - 8);
    if (double(sizes2[1]) != double(points) * double(step))
      fail(what, " is corrupt: compressed data unpacks to ", sizes2[1], " bytes, expected ",
           points * step);
  } else {
    long long columns = 0;
    for (long long c : counts) columns += c;
    long long rows = 0;
    while (rows < points && next_line(text, pos, line)) {
      ++n;
      const auto t = tokens(line);
      if (t.empty()) continue;
      if (static_cast<long long>(t.size()) != columns)
        fail(what, " is corrupt: line ", n, ": expected ", columns, " values, got ", t.size());
      for (const auto& v : t)
        if (!number(v)) fail(what, " is corrupt: line ", n, ": '", v, "' is not a number");
      ++rows;
    }
    if (rows < points)
      fail(what, " is truncated: ", points, " points declared, ", rows, " data lines");
  }
}

void check_ply(const std::string& path, const std::string& text) {
  const std::string what = "load_cloud: '" + path + "'";
  size_t pos = 0;
  std::string line;
  if (!next_line(text, pos, line) || tokens(line) != std::vector<std::string>{"ply"})
    fail(what, " is corrupt or not a PLY file: the first line is not 'ply'");
  std::string format;
  struct Element {
    std::string name;
    long long count = 0;
    long long stride = 0;
    bool has_list = false;
    std::vector<std::string> props;
  };
  std::vector<Element> elements;
  bool end = false;
  int n = 1;
  static const std::map<std::string, int> kSize = {
      {"char", 1},  {"uchar", 1},   {"int8", 1},   {"uint8", 1},  {"short", 2}, {"ushort", 2},
      {"int16", 2}, {"uint16", 2},  {"int", 4},    {"uint", 4},   {"int32", 4}, {"uint32", 4},
      {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
  while (!end && next_line(text, pos, line)) {
    ++n;
    const auto t = tokens(line);
    if (t.empty()) continue;
    if (t[0] == "comment" || t[0] == "obj_info") continue;
    if (t[0] == "format") {
      if (t.size() != 3 ||
          (t[1] != "ascii" && t[1] != "binary_little_endian" && t[1] != "binary_big_endian"))
        fail(what, " is corrupt: line ", n, ": bad format line '", line, "'");
      format = t[1];
    } else if (t[0] == "element") {
      long long count = 0;
      if (t.size() != 3 || !whole(t[2], count))
        fail(what, " is corrupt: line ", n, ": bad element line '", line, "'");
      // An entry takes at least one byte: a larger count cannot be in the file, and bounding it
      // keeps count x stride from wrapping around.
      if (count > static_cast<long long>(text.size()))
        fail(what, " is corrupt: line ", n, ": element '", t[1], "' declares ", count,
             " entries, more than the file's ", text.size(), " bytes can hold");
      elements.push_back({t[1], count, 0, false, {}});
    } else if (t[0] == "property") {
      if (elements.empty()) fail(what, " is corrupt: line ", n, ": property before any element");
      Element& e = elements.back();
      if (t.size() == 5 && t[1] == "list" && kSize.count(t[2]) && kSize.count(t[3])) {
        e.has_list = true;
        e.props.push_back(t[4]);
      } else if (t.size() == 3 && kSize.count(t[1])) {
        e.stride += kSize.at(t[1]);
        e.props.push_back(t[2]);
      } else {
        fail(what, " is corrupt: line ", n, ": bad property line '", line, "'");
      }
    } else if (t[0] == "end_header") {
      end = true;
    } else {
      fail(what, " is corrupt: line ", n, ": unexpected '", t[0], "'");
    }
  }
  if (format.empty()) fail(what, " is corrupt: no format line");
  if (!end) fail(what, " is corrupt: no end_header");
  const Element* vertex = nullptr;
  for (const auto& e : elements)
    if (e.name == "vertex") vertex = &e;
  if (!vertex) fail(what, " has no vertex element");
  for (const char* need : {"x", "y", "z"})
    if (std::find(vertex->props.begin(), vertex->props.end(), need) == vertex->props.end())
      fail(what, " has no x, y, z fields");
  if (vertex->count == 0) fail(what, " has no points");
  // Data size of the leading fixed-size elements (through the vertex element).
  long long need_bytes = 0, need_lines = 0;
  for (const auto& e : elements) {
    if (e.has_list) break;
    need_bytes += e.count * e.stride;
    need_lines += e.count;
    if (&e == vertex) break;
  }
  const size_t rest = text.size() - std::min(pos, text.size());
  if (format == "ascii") {
    long long lines = 0;
    while (lines < need_lines && next_line(text, pos, line)) {
      const auto t = tokens(line);
      for (const auto& v : t)
        if (!number(v))
          fail(what, " is corrupt: data line ", lines + 1, ": '", v, "' is not a number");
      if (!t.empty()) ++lines;
    }
    if (lines < need_lines)
      fail(what, " is truncated: ", need_lines, " data lines expected, ", lines, " found");
  } else if (double(rest) < double(need_bytes)) {
    fail(what, " is truncated: ", need_bytes, " bytes of data expected, the file has ", rest);
  }
}

}  // namespace

void save_cloud(const PointCloud& cloud, const std::string& path, const CloudFileOptions& options) {
  const std::string what = "save_cloud";
  gate_write(path, what.c_str());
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

  const std::string tmp = temp_name(path);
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

// The PCL parse itself, in whatever process runs it.
static PointCloud parse_cloud(const std::string& path, Kind kind) {
  const std::string what = "load_cloud";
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
  if (rc < 0)
    fail(what, ": '", path, "' is corrupt or not a ", kind == Kind::kPcd ? "PCD" : "PLY",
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
  return cloud;
}

void check_cloud_text(const std::string& path, const std::string& text) {
  if (kind_of(path, "load_cloud") == Kind::kPcd)
    check_pcd(path, text);
  else
    check_ply(path, text);
}

PointCloud load_cloud(const std::string& path) {
  const std::string what = "load_cloud";
  gate_read(path, what.c_str());
  const Kind kind = kind_of(path, what);
  std::error_code ec;
  if (!fs::exists(path, ec)) fail(what, ": '", path, "' is missing");
  if (fs::is_directory(path, ec)) fail(what, ": '", path, "' is a folder, not a cloud file");
  if (fs::file_size(path, ec) == 0) fail(what, ": '", path, "' is empty (0 bytes)");

  pcl_impl::check_cloud_text(path, read_file(path, what));
  // PCL's readers are not hardened against hostile files either (an assertion aborts the
  // process): the parse runs in a child (core/common/jail.h) and the points come back packed.
  const std::string packed = run_jailed(what + ": '" + path + "'", [&] {
    PointCloud parsed = parse_cloud(path, kind);
    std::string out(sizeof(int32_t) * 3, '\0');
    const int32_t head[3] = {parsed.width, parsed.height, parsed.has_color() ? 1 : 0};
    std::memcpy(out.data(), head, sizeof head);
    out.append(reinterpret_cast<const char*>(parsed.points.data()),
               parsed.points.size() * sizeof(Eigen::Vector3f));
    out.append(reinterpret_cast<const char*>(parsed.colors.data()),
               parsed.colors.size() * sizeof(cv::Vec3b));
    return out;
  });
  PointCloud cloud;
  int32_t head[3] = {0, 0, 0};
  if (packed.size() < sizeof head)
    fail(what, ": '", path, "': the parser returned a partial answer");
  std::memcpy(head, packed.data(), sizeof head);
  const size_t per_point = sizeof(Eigen::Vector3f) + (head[2] ? sizeof(cv::Vec3b) : 0);
  const size_t n_points = (packed.size() - sizeof head) / per_point;
  if (sizeof head + n_points * per_point != packed.size())
    fail(what, ": '", path, "': the parser returned a partial answer");
  cloud.points.resize(n_points);
  std::memcpy(cloud.points.data(), packed.data() + sizeof head, n_points * sizeof(Eigen::Vector3f));
  if (head[2]) {
    cloud.colors.resize(n_points);
    std::memcpy(cloud.colors.data(),
                packed.data() + sizeof head + n_points * sizeof(Eigen::Vector3f),
                n_points * sizeof(cv::Vec3b));
  }
  cloud.width = head[0];
  cloud.height = head[1];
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

}  // namespace xg::pcl_impl
