#pragma once
// Synthetic scenes: procedural objects (core/objects) resting stably in random poses on a table,
// rendered top-down (the canonical Scene with ground-truth masks) and through a perspective
// RGB-D camera with sensor noise. Deterministic for (split, seed).
#include <Eigen/Geometry>

#include <cstdint>
#include <string>
#include <vector>

#include "core/objects/families.h"
#include "core/objects/object.h"
#include "core/render/scene_renderer.h"
#include "core/scene/scene.h"

namespace xg {

// Randomisation towards real captures (off by default: scenes stay as they were). Everything is
// drawn from the scene's seed by a generator of its own, so the objects, their poses and the
// labels of the canonical scene are those of the same scene without it, apart from the objects cut
// by the canvas edge, which are added after the others.
struct SceneRealism {
  bool enabled = false;
  double bin_fraction = 0.35;         // scenes in a bin: 4 walls just outside the canvas
  double clutter_fraction = 0.4;      // scenes with 1-4 distractors (label 0) outside the canvas
  double edge_object_fraction = 0.3;  // scenes with 1-2 objects cut by the canvas edge (labelled)
  double textured_object_fraction = 0.4;  // objects with a pattern
  double shiny_object_fraction = 0.1;     // objects with holes in their depth (20-90 %)
  double classic_camera_fraction = 0.25;  // scenes with the default camera (0.45-0.65 m, 25 deg)
};

struct SyntheticSceneOptions {
  Split split = Split::Train;
  uint64_t seed = 0;
  int max_objects = 3;          // scenes hold 1..max_objects objects...
  double multi_fraction = 0.4;  // ...with this probability of more than one
  TopDownOptions view;          // canonical scene size and resolution
  double gap_m = 0.01;          // least clearance between objects' footprints
  bool render_camera = true;    // also render the perspective RGB-D view
  CameraRenderOptions camera;   // intrinsics and noise; the pose is drawn per scene
  // User objects (e.g. from load_object_mesh): when non-empty, each scene's objects are drawn
  // from this list (uniformly, deterministic for the seed) instead of the procedural families.
  std::vector<Object> user_objects;
  // With user objects: place every one of them exactly once, in order (a cluttered scene from a
  // list of files), instead of drawing 1..max_objects from the list. Throws when one cannot be
  // placed.
  bool each_user_object_once = false;
  // >= 0: rest every object on its stable face of this rank (0 = the most probable, see
  // core/objects/rest_pose.h; clamped to the faces it has), turned by a random yaw; < 0: a random
  // stable face drawn by probability.
  int rest_pose_rank = -1;
  // Table, bin, object and light appearance, sensor models, camera poses and intrinsics drawn
  // per scene (docs in synthetic.cpp). The canonical view keeps its exact geometry.
  SceneRealism realism;
};

struct SyntheticScene {
  Scene scene;                           // labels 1..n in object order, object_info filled
  RgbdFrame camera;                      // empty when render_camera is false
  std::vector<Object> objects;           // object frame geometry
  std::vector<Eigen::Isometry3d> poses;  // world_from_object
  std::vector<RenderItem> items;         // the world-frame meshes that were rendered (objects)
  std::vector<RenderItem> surroundings;  // with realism: walls and distractors (label 0)
  std::string sensor;                    // with realism: the camera model drawn ("" otherwise)
};

// Throws xg::Error when no object fits the scene after many tries (a view too small).
SyntheticScene generate_scene(const SyntheticSceneOptions& options);

}  // namespace xg
