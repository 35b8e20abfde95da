#include "core/dataset/dataset.h"
#include "core/io/image_codec.h"

#include <signal.h>
#include <unistd.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <vector>

#include "core/cloud/reproject.h"
#include "core/common/error.h"
#include "core/common/hash.h"
#include "core/common/launch_env.h"
#include "core/common/path_gate.h"
#include "core/dataset/label_file.h"
#include "core/formats/rgbd_files.h"
#include "core/io/atomic_file.h"
#include "core/io/json_int.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace xg {

namespace {

json params_json(const DatasetParams& p) {
  json g = json::array();
  for (const auto& d : p.grippers) {
    char hash[17];
    std::snprintf(hash, sizeof hash, "%016llx", (unsigned long long)d.hash);
    g.push_back({{"name", d.name},
                 {"hash", hash},
                 {"fingers", d.fingers},
                 {"w_min_mm", d.w_min_mm},
                 {"w_max_mm", d.w_max_mm}});
  }
  json out = {{"format", "xgrasp-dataset"},
          {"version", kDatasetFormatVersion},
          {"split", split_name(p.split)},
          {"seed", p.seed},
          {"scenes", p.scenes},
          {"grippers", g},
          {"point_stride_px", p.sampling.stride_px},
          {"point_margin_px", p.sampling.margin_px},
          {"rows", p.rows},
          {"cols", p.cols},
          {"mm_per_px", p.m_per_px * 1000},
          {"max_objects", p.max_objects},
          {"multi_fraction", p.multi_fraction},
          {"camera", p.camera},
          {"scene_seed_rule", "scene k uses seed * 1000000 + k"}};
  if (p.realism) out["realism"] = true;  // absent: a dataset of before, or without it
  return out;
}

// This host's name as a file-name part (temp folders of launches on several hosts share a folder).
std::string this_host() {
  return safe_file_name(host_name());
}

std::string hex64(uint64_t v) {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", (unsigned long long)v);
  return b;
}

std::string encode_image(const cv::Mat& m, const std::string& ext) {
  std::vector<uchar> bytes;
  if (!xg::encode_image_bytes(ext, m, bytes)) fail("write_dataset_scene: cannot encode ", ext);
  return std::string(bytes.begin(), bytes.end());
}

json parse_json_file(const std::string& path, const std::string& what) {
  try {
    return json::parse(read_file(path, what));
  } catch (const json::exception& e) {
    fail(what, ": '", path, "' is not valid JSON: ", e.what());
  }
}

}  // namespace

Shard Shard::parse(const std::string& text) {
  int k = 0, n = 0;
  char extra = 0;
  if (std::sscanf(text.c_str(), "%d/%d%c", &k, &n, &extra) != 2 || n < 1 || k < 1 || k > n)
    fail("shard '", text, "' must be K/N with 1 <= K <= N (e.g. 2/4)");
  return {k, n};
}

std::string scene_dir_name(int scene) {
  char b[32];
  std::snprintf(b, sizeof b, "scene-%06d", scene);
  return b;
}

namespace {

// Whether process `pid` of this host has ended: no such process, or a zombie (killed, not yet
// reaped: an orphan whose new parent is slow to reap it still answers kill(pid, 0)).
bool process_gone(pid_t pid) {
  if (::kill(pid, 0) != 0) return errno == ESRCH;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  const size_t paren = text.rfind(')');
  return paren != std::string::npos && paren + 2 < text.size() && text[paren + 2] == 'Z';
}

}  // namespace

void open_dataset(const std::string& dir, const DatasetParams& params) {
  if (params.scenes < 1 || params.scenes > kMaxDatasetScenes)
    fail("open_dataset: scene count must be in [1, 999999], got ", params.scenes);
  if (params.grippers.empty()) fail("open_dataset: no grippers given");
  gate_write(dir, "open_dataset");
  std::error_code made;
  fs::create_directories(fs::path(dir) / "scenes", made);
  if (made) fail("open_dataset: cannot create '", dir, "/scenes': ", made.message());
  const fs::path meta = fs::path(dir) / "dataset.json";
  json want = params_json(params);
  if (fs::exists(meta)) {
    json have = parse_json_file(meta.string(), "open_dataset");
    for (auto it = want.begin(); it != want.end(); ++it)
      if (!have.contains(it.key()) || have[it.key()] != it.value())
        fail("open_dataset: '", dir, "' holds a dataset with ", it.key(), " = ",
             have.contains(it.key()) ? have[it.key()].dump() : "(missing)", ", not ",
             it.value().dump(), " (use another --out or the same parameters)");
  } else {
    write_file_atomic(meta.string(), want.dump(2) + "\n");
  }
  // Leftovers of interrupted runs: temp folders are never part of a sample. Other launches may be
  // writing into the same folder right now (shards on a shared filesystem): only this host's
  // temp folders of processes that are gone, and other hosts' older than a day, are removed.
  const std::string mine = ".tmp." + this_host() + ".";
  const auto day_ago = fs::file_time_type::clock::now() - std::chrono::hours(24);
  for (const auto& e : fs::directory_iterator(fs::path(dir) / "scenes")) {
    const std::string name = e.path().filename().string();
    const size_t at = name.find(".tmp.");
    if (at == std::string::npos) continue;
    std::error_code ec;
    bool stale = false;
    const std::string suffix = name.substr(at + 5);
    const bool old_form =  // "scene-000001.tmp.PID", written before the host joined the name
        !suffix.empty() && suffix.find_first_not_of("0123456789") == std::string::npos;
    if (name.compare(at, mine.size(), mine) == 0 || old_form) {
      const char* digits = old_form ? suffix.c_str() : name.c_str() + at + mine.size();
      const long pid = std::strtol(digits, nullptr, 10);
      stale = pid <= 0 || pid > INT32_MAX || process_gone(pid_t(pid));  // no pid_t wraps to -1
    } else {
      const auto t = fs::last_write_time(e.path(), ec);
      stale = ec || t < day_ago;
    }
    if (stale) fs::remove_all(e.path(), ec);
  }
}

void check_dataset_params(const DatasetParams& p, const std::string& path) {
  auto bad = [&](const char* what, const auto& value, const char* range) {
    fail("read_dataset: '", path, "': ", what, " is ", value, ", expected ", range);
  };
  if (p.scenes < 1 || p.scenes > kMaxDatasetScenes) bad("scenes", p.scenes, "1 to 999999");
  if (p.rows < 8 || p.rows > 8192) bad("rows", p.rows, "8 to 8192");
  if (p.cols < 8 || p.cols > 8192) bad("cols", p.cols, "8 to 8192");
  if (!(p.m_per_px >= 1e-5 && p.m_per_px <= 0.1))
    bad("mm_per_px", p.m_per_px * 1000, "0.01 to 100");
  if (p.sampling.stride_px < 1 || p.sampling.stride_px > 1024)
    bad("point_stride_px", p.sampling.stride_px, "1 to 1024");
  if (p.sampling.margin_px < 0 || p.sampling.margin_px > 8192)
    bad("point_margin_px", p.sampling.margin_px, "0 to 8192");
  if (p.max_objects < 1 || p.max_objects > 1000) bad("max_objects", p.max_objects, "1 to 1000");
  if (!(p.multi_fraction >= 0 && p.multi_fraction <= 1))
    bad("multi_fraction", p.multi_fraction, "0 to 1");
  if (p.grippers.empty()) fail("read_dataset: '", path, "' lists no gripper");
  for (const auto& g : p.grippers) {
    // The name becomes part of a file name (labels-NAME.xgl): nothing that leaves the folder.
    if (g.name.empty() || g.name.size() > 128 || g.name == "." || g.name == ".." ||
        g.name.find_first_of("/\\") != std::string::npos || g.name.find('\0') != std::string::npos)
      fail("read_dataset: '", path, "': gripper name '", g.name.substr(0, 128),
           "' is not a plain file-name part");
    if (g.fingers < 2 || g.fingers > 16) bad("a gripper's finger count", g.fingers, "2 to 16");
    if (!(std::isfinite(g.w_min_mm) && std::isfinite(g.w_max_mm) && g.w_min_mm >= 0 &&
          g.w_min_mm < g.w_max_mm && g.w_max_mm < 10000))
      fail("read_dataset: '", path, "': gripper '", g.name, "' has widths ", g.w_min_mm, " to ",
           g.w_max_mm, " mm, expected 0 <= w_min < w_max");
  }
}

DatasetParams read_dataset_params(const std::string& dir) {
  const std::string path = (fs::path(dir) / "dataset.json").string();
  json j = parse_json_file(path, "read_dataset");
  DatasetParams p;
  try {
    if (j.value("format", "") != "xgrasp-dataset")
      fail("read_dataset: '", path, "' is not an xgrasp dataset");
    if (json_int<int>(j.at("version")) != kDatasetFormatVersion)
      fail("read_dataset: '", path, "' has version ", j.at("version").dump(), ", expected ",
           kDatasetFormatVersion);
    p.split = parse_split(j.at("split").get<std::string>());
    p.seed = json_int<uint64_t>(j.at("seed"));
    p.scenes = json_int<int>(j.at("scenes"));
    for (const auto& g : j.at("grippers"))
      p.grippers.push_back({g.at("name").get<std::string>(),
                            std::stoull(g.at("hash").get<std::string>(), nullptr, 16),
                            json_int<int>(g.at("fingers")), g.at("w_min_mm").get<double>(),
                            g.at("w_max_mm").get<double>()});
    p.sampling.stride_px = json_int<int>(j.at("point_stride_px"));
    p.sampling.margin_px = json_int<int>(j.at("point_margin_px"));
    p.rows = json_int<int>(j.at("rows"));
    p.cols = json_int<int>(j.at("cols"));
    p.m_per_px = j.at("mm_per_px").get<double>() / 1000;
    p.max_objects = json_int<int>(j.at("max_objects"));
    p.multi_fraction = j.at("multi_fraction").get<double>();
    p.camera = j.at("camera").get<bool>();
    p.realism = j.value("realism", false);
  } catch (const json::exception& e) {
    fail("read_dataset: '", path, "': ", e.what());
  } catch (const std::logic_error& e) {  // std::stoull on a hash that is not hexadecimal
    fail("read_dataset: '", path, "': a gripper hash is not a hexadecimal number");
  }
  check_dataset_params(p, path);
  return p;
}

bool scene_complete(const std::string& dir, int scene) {
  return fs::exists(fs::path(dir) / "scenes" / scene_dir_name(scene) / "manifest.json");
}

void write_dataset_scene(const std::string& dir, const DatasetParams& p, int scene,
                         const std::vector<const RuleAtlas*>& rules, int threads) {
  if (rules.size() != p.grippers.size())
    fail("write_dataset_scene: ", rules.size(), " rule atlases for ", p.grippers.size(),
         " grippers");
  if (scene < 0 || scene >= p.scenes)
    fail("write_dataset_scene: scene ", scene, " outside [0, ", p.scenes, ")");
  SyntheticSceneOptions o;
  o.split = p.split;
  o.seed = p.seed * 1000000ULL + uint64_t(scene);
  o.max_objects = p.max_objects;
  o.multi_fraction = p.multi_fraction;
  o.view.rows = p.rows;
  o.view.cols = p.cols;
  o.view.m_per_px = p.m_per_px;
  o.render_camera = p.camera;
  o.realism.enabled = p.realism;
  SyntheticScene s = generate_scene(o);
  s.scene.name = scene_dir_name(scene);

  // Every file as bytes first, then one temp folder, a manifest, and a rename.
  std::vector<std::pair<std::string, std::string>> files;
  auto points = sample_grasp_points(s.scene.objects, p.sampling);
  for (size_t g = 0; g < rules.size(); ++g) {
    if (std::abs(rules[g]->m_per_px() - p.m_per_px) > 1e-12)
      fail("write_dataset_scene: gripper '", p.grippers[g].name, "' atlas at ",
           rules[g]->m_per_px() * 1000, " mm/px does not match the dataset at ", p.m_per_px * 1000,
           " mm/px");
    LabelFile l;
    l.gripper = p.grippers[g].name;
    l.gripper_hash = p.grippers[g].hash;
    l.finger_count = p.grippers[g].fingers;
    l.mm_per_px = p.m_per_px * 1000;
    l.points = points;
    l.feasible = label_points(*rules[g], s.scene.objects, points, threads);
    files.push_back({"labels-" + p.grippers[g].name + ".xgl", encode_labels(l)});
  }
  if (p.camera) {
    files.push_back({"camera-rgb.png", encode_image(s.camera.rgb, ".png")});
    files.push_back({"camera-depth.tiff", encode_image(s.camera.depth, ".tiff")});
    const auto& k = s.camera.intrinsics;
    json pose = json::array();
    const Eigen::Matrix4d m = s.camera.world_from_camera.matrix();
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) pose.push_back(m(r, c));
    json cam = {{"fx", k.fx},         {"fy", k.fy},
                {"cx", k.cx},         {"cy", k.cy},
                {"width", k.width},   {"height", k.height},
                {"depth_scale", 1.0}, {"world_from_camera", pose}};
    files.push_back({"camera.json", cam.dump(2) + "\n"});
  }
  const fs::path final_dir = fs::path(dir) / "scenes" / scene_dir_name(scene);
  gate_write(final_dir.string(), "write_dataset_scene");
  const fs::path tmp =
      final_dir.string() + ".tmp." + this_host() + "." + std::to_string(::getpid());
  fs::remove_all(tmp);
  save_scene(s.scene, tmp.string());  // creates tmp (itself atomically)
  // Removed unless it becomes the scene (a full disk, say, stops the files below).
  TempDir folder(final_dir.string(), "write_dataset_scene", tmp.string(), /*adopt=*/true);
  json manifest = {{"scene", scene}, {"files", json::array()}};
  for (const char* name : {"rgb.png", "height.tiff", "valid.png", "objects.png", "scene.json"}) {
    std::string bytes = read_file((tmp / name).string(), "write_dataset_scene");
    manifest["files"].push_back(
        {{"name", name}, {"bytes", bytes.size()}, {"fnv1a64", hex64(fnv1a64(bytes))}});
  }
  folder.fill([&] {
    for (const auto& [name, bytes] : files) {
      write_file_atomic((tmp / name).string(), bytes);
      manifest["files"].push_back(
          {{"name", name}, {"bytes", bytes.size()}, {"fnv1a64", hex64(fnv1a64(bytes))}});
    }
    write_file_atomic((tmp / "manifest.json").string(), manifest.dump(2) + "\n");
  });
  // Another launch given the same scene (a duplicate shard) makes the same bytes: whichever
  // finishes first stands, and the other's copy is dropped. A damaged copy is replaced.
  if (scene_complete(dir, scene) && verify_scene(dir, scene).empty()) {
    folder.discard();
    return;
  }
  try {
    folder.commit();
  } catch (const Error&) {
    if (scene_complete(dir, scene) && verify_scene(dir, scene).empty()) return;
    throw;
  }
}

std::string verify_scene(const std::string& dir, int scene) {
  const fs::path d = fs::path(dir) / "scenes" / scene_dir_name(scene);
  json manifest;
  try {
    manifest = json::parse(read_file((d / "manifest.json").string(), "verify_scene"));
    for (const auto& f : manifest.at("files")) {
      const std::string name = f.at("name").get<std::string>();
      // A scene's files sit in its folder: a name with a path in it points elsewhere.
      if (name.empty() || name == "." || name == ".." || name.find_first_of("/\\") != name.npos)
        return (d / "manifest.json").string() + ": file name '" + name.substr(0, 128) +
               "' is not a plain file name";
      const fs::path file = d / name;
      std::error_code ec;  // a name too long for the file system reads as missing, not a throw
      if (!fs::exists(file, ec)) return file.string() + ": missing";
      std::string bytes = read_file(file.string(), "verify_scene");
      if (bytes.size() != json_int<size_t>(f.at("bytes")))
        return file.string() + ": " + std::to_string(bytes.size()) + " bytes, manifest says " +
               f.at("bytes").dump();
      if (hex64(fnv1a64(bytes)) != f.at("fnv1a64").get<std::string>())
        return file.string() + ": checksum mismatch (corrupt)";
    }
  } catch (const json::exception& e) {
    return (d / "manifest.json").string() + ": " + e.what();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

void check_scene_labels(const DatasetParams& p, const DatasetGripper& g, const Scene& s,
                        const LabelFile& l, const std::string& path) {
  // !(|a - b| <= tol) rather than |a - b| > tol: a NaN resolution must fail, not pass.
  if (s.rows() != p.rows || s.cols() != p.cols || !(std::abs(s.m_per_px - p.m_per_px) <= 1e-9))
    fail("read_dataset: the scene beside '", path, "' is ", s.cols(), " x ", s.rows(), " at ",
         s.m_per_px * 1000, " mm/px, dataset.json says ", p.cols, " x ", p.rows, " at ",
         p.m_per_px * 1000);
  if (l.gripper != g.name || l.gripper_hash != g.hash || l.finger_count != g.fingers ||
      !(std::abs(l.mm_per_px - p.m_per_px * 1000) <= 1e-9))
    fail("read_labels: '", path, "' was made for gripper '", l.gripper, "' (", l.finger_count,
         " fingers, ", l.mm_per_px, " mm/px), dataset.json says '", g.name, "' (", g.fingers,
         " fingers, ", p.m_per_px * 1000, " mm/px) or another gripper hash");
  check_label_points(l, s.cols(), s.rows(), path);
  for (size_t k = 0; k < l.points.size(); ++k)
    if (l.points[k].target > s.object_info.size())
      fail("read_labels: '", path, "' point ", k, " targets object ", l.points[k].target,
           ", the scene has ", s.object_info.size());
}

Scene load_dataset_scene(const std::string& scene_dir) {
  Scene s = load_scene(scene_dir);
  check_scene_objects(s, scene_dir);
  return s;
}

void check_scene_objects(const Scene& s, const std::string& dir) {
  if (!s.has_ground_truth()) fail("read_dataset: scene '", dir, "' has no objects.png");
  std::set<int> listed;
  for (const auto& o : s.object_info) {
    if (o.label < 1 || o.label > 65535 || !listed.insert(o.label).second)
      fail("read_dataset: '", dir, "/scene.json' lists object label ", o.label,
           o.label < 1 || o.label > 65535 ? " (outside 1 to 65535)" : " twice");
  }
  std::vector<int64_t> pixels(65536, 0);
  for (int v = 0; v < s.objects.rows; ++v) {
    const uint16_t* row = s.objects.ptr<uint16_t>(v);
    for (int u = 0; u < s.objects.cols; ++u) ++pixels[row[u]];
  }
  for (int label = 1; label < 65536; ++label)
    if (pixels[size_t(label)] > 0 && !listed.count(label))
      fail("read_dataset: '", dir, "/objects.png' has ", pixels[size_t(label)], " pixels of label ",
           label, ", which scene.json does not list");
  for (int label : listed)
    if (pixels[size_t(label)] == 0)
      fail("read_dataset: '", dir, "/scene.json' lists object label ", label,
           ", which no pixel of objects.png has");
}

DatasetReport inspect_dataset(const std::string& dir, int max_scenes) {
  DatasetParams p = read_dataset_params(dir);
  DatasetReport r;
  for (const auto& g : p.grippers) r.per_gripper[g.name];
  for (int k = 0; k < p.scenes && (max_scenes < 0 || r.scenes_complete < max_scenes); ++k) {
    if (!scene_complete(dir, k)) {
      ++r.scenes_missing;
      continue;
    }
    std::string problem = verify_scene(dir, k);
    if (!problem.empty()) {
      r.problems.push_back(problem);
      continue;
    }
    const fs::path d = fs::path(dir) / "scenes" / scene_dir_name(k);
    Scene s;
    try {
      s = load_dataset_scene(d.string());
    } catch (const Error& e) {
      r.problems.push_back(e.what());
      continue;
    }
    ++r.scenes_complete;
    for (const auto& o : s.object_info) {
      ++r.objects_per_family[o.family];
      ++(o.complex ? r.complex_objects : r.simple_objects);
    }
    for (const auto& g : p.grippers) {
      const std::string path = (d / ("labels-" + g.name + ".xgl")).string();
      LabelFile l;
      try {
        l = read_labels(path);
        check_scene_labels(p, g, s, l, path);
      } catch (const Error& e) {
        r.problems.push_back(e.what());
        continue;
      }
      auto& pg = r.per_gripper[g.name];
      for (const ActionSet& a : l.feasible) {
        ++pg.points;
        int n = a.count();
        pg.actions += kNumActions;
        pg.actions_feasible += n;
        if (n == 0) continue;
        ++pg.points_feasible;
        auto q = action_qualities(a);
        for (int x = 0; x < kNumActions; ++x)
          if (a.test(x / kNumWidths, x % kNumWidths))
            ++pg.q_histogram[size_t(std::min(9, int(q[size_t(x)] * 10)))];
      }
    }
  }
  return r;
}

Scene dataset_camera_view(const std::string& scene_dir, const Scene& canonical) {
  const fs::path d(scene_dir);
  RgbdFrame frame = load_rgbd((d / "camera-rgb.png").string(), (d / "camera-depth.tiff").string(),
                              (d / "camera.json").string());
  SceneFromCloudOptions o;
  o.rows = canonical.rows();
  o.cols = canonical.cols();
  o.m_per_px = canonical.m_per_px;
  Scene view = scene_from_rgbd(frame, o);
  view.objects = canonical.objects.clone();
  view.object_info = canonical.object_info;
  return view;
}

}  // namespace xg
