#pragma once
// The XG-Dataset on disk (docs/dataset-format.md): synthetic scenes relabelled for several
// grippers by the decision rule. Scene k of a dataset depends only on (split, seed, k), so
// shards made anywhere merge into the same files, and two runs give byte-identical output.
//
//   DIR/dataset.json                 parameters (written first; a rerun must match them)
//   DIR/scenes/scene-000042/         one sample, written into a temp folder and renamed:
//       rgb.png height.tiff valid.png objects.png scene.json   the canonical scene
//       camera-rgb.png camera-depth.tiff camera.json           the perspective noisy view
//       labels-<gripper>.xgl                                   decision-rule labels
//       manifest.json                                          sizes + checksums of the above
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/dataset/label_file.h"
#include "core/gripper/atlas.h"
#include "core/label/labeler.h"
#include "core/objects/families.h"
#include "core/scene/synthetic.h"

namespace xg {

inline constexpr int kDatasetFormatVersion = 1;

struct DatasetGripper {
  std::string name;
  uint64_t hash = 0;
  int fingers = 0;
  double w_min_mm = 0, w_max_mm = 0;
};

struct DatasetParams {
  Split split = Split::Train;
  uint64_t seed = 0;
  int scenes = 0;  // total scenes of the dataset (over all shards)
  std::vector<DatasetGripper> grippers;
  PointSampling sampling;
  int rows = kDefaultSceneSize, cols = kDefaultSceneSize;
  double m_per_px = kDefaultMetresPerPixel;
  int max_objects = 3;
  double multi_fraction = 0.4;
  bool camera = true;
  bool realism = false;  // SceneRealism: appearance, sensor models and camera poses drawn per scene
};

// Shard K of N (1-based) owns scenes k with k % N == K - 1. Parses "K/N"; throws on "5/3",
// "0/2", "a/b" naming the value.
struct Shard {
  int index = 1, count = 1;
  static Shard parse(const std::string& text);
  bool owns(int scene) const { return scene % count == index - 1; }
};

std::string scene_dir_name(int scene);  // "scene-000042"

// Creates DIR/dataset.json, or checks that an existing one has the same parameters (throws
// naming the first difference). Removes leftover temp folders of interrupted runs.
void open_dataset(const std::string& dir, const DatasetParams& params);
// Reads DIR/dataset.json and checks every value's range (check_dataset_params); throws xg::Error
// naming the file and the value.
DatasetParams read_dataset_params(const std::string& dir);
inline constexpr int kMaxDatasetScenes = 999999;  // scene-NNNNNN folders; the paper has 54 k
// Scene count, sizes, resolution, sampling and grippers (names that stay file-name parts,
// finger counts, widths) within range; throws xg::Error naming `path` and the value.
void check_dataset_params(const DatasetParams& params, const std::string& path);

// True when the scene's folder exists with a manifest (it was completed).
bool scene_complete(const std::string& dir, int scene);

// Generates, labels and writes scene k atomically. `rules[g]` is the compiled atlas of
// params.grippers[g]. Threads: 0 = OpenMP default.
void write_dataset_scene(const std::string& dir, const DatasetParams& params, int scene,
                         const std::vector<const RuleAtlas*>& rules, int threads = 0);

// What `xgrasp predict --rgb --depth` sees of a dataset scene folder `scene_dir`: its noisy
// perspective frame (camera-rgb.png, camera-depth.tiff, camera.json) through the cloud pipeline
// onto the canonical grid of `canonical`, with the canonical scene's true object masks. Throws
// xg::Error naming the file when the frame is missing or bad.
Scene dataset_camera_view(const std::string& scene_dir, const Scene& canonical);

// Checks every file of a completed scene against its manifest; returns "" or the problem,
// naming the file.
std::string verify_scene(const std::string& dir, int scene);

// Throws xg::Error naming `path` when a scene or its label file (intact, checksums matching) does
// not belong to the dataset: the scene's size or resolution differs from dataset.json, or the
// labels were made for another gripper, finger count or resolution, or hold a point off the
// scene or a target label the scene lacks.
void check_scene_labels(const DatasetParams& params, const DatasetGripper& gripper,
                        const Scene& scene, const LabelFile& labels, const std::string& path);

// Throws xg::Error naming `dir` unless the scene's ground truth is consistent: scene.json lists
// each object label once, in [1, 65535], every label in objects.png is listed, and every listed
// object has at least one pixel.
void check_scene_objects(const Scene& scene, const std::string& dir);
// load_scene(scene_dir) followed by check_scene_objects: how every reader of a dataset (inspect,
// the sheet, the trainers) loads a scene.
Scene load_dataset_scene(const std::string& scene_dir);

struct DatasetReport {
  int scenes_complete = 0;
  int scenes_missing = 0;
  std::vector<std::string> problems;              // corrupt files, named
  std::map<std::string, int> objects_per_family;  // over complete scenes
  int simple_objects = 0, complex_objects = 0;
  struct PerGripper {
    int64_t points = 0, points_feasible = 0;  // points with >= 1 feasible action
    int64_t actions = 0, actions_feasible = 0;
    std::vector<int64_t> q_histogram = std::vector<int64_t>(10, 0);  // feasible actions' q
  };
  std::map<std::string, PerGripper> per_gripper;
};

// Reads every scene (verifying checksums); `max_scenes` < 0 means all.
DatasetReport inspect_dataset(const std::string& dir, int max_scenes = -1);

}  // namespace xg
