// SimWorld: the objects of a scene with their poses, from a synthetic scene in memory or
// regenerated from a saved one.
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>

#include "core/common/error.h"
#include "core/objects/families.h"
#include "core/objects/random.h"
#include "core/sim/sim.h"

namespace xg {

namespace {

// Inverse of x ^= x >> s on 64 bits.
uint64_t unxorshift(uint64_t y, int s) {
  uint64_t x = y;
  for (int k = 0; k < 64 / s + 1; ++k) x = y ^ (x >> s);
  return x;
}

// Inverse of an odd multiplier modulo 2^64 (Newton iteration, each step doubles the bits).
uint64_t inverse_odd(uint64_t c) {
  uint64_t inv = c;
  for (int k = 0; k < 6; ++k) inv *= 2 - c * inv;
  return inv;
}

// Inverse of mix64 (random.h): undo each step in reverse order.
uint64_t unmix64(uint64_t x) {
  x = unxorshift(x, 31);
  x *= inverse_odd(0x94d049bb133111ebULL);
  x = unxorshift(x, 27);
  x *= inverse_odd(0xbf58476d1ce4e5b9ULL);
  x = unxorshift(x, 30);
  return x - 0x9e3779b97f4a7c15ULL;
}

// Share of pixels whose labels agree.
double label_agreement(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return 0;
  return double(cv::countNonZero(a == b)) / double(a.total());
}

}  // namespace

SimWorld sim_world(const SyntheticScene& synthetic) {
  if (synthetic.objects.size() != synthetic.poses.size())
    fail("sim_world: ", synthetic.objects.size(), " objects but ", synthetic.poses.size(),
         " poses");
  SimWorld w;
  w.scene = synthetic.scene;
  for (size_t k = 0; k < synthetic.objects.size(); ++k)
    w.bodies.push_back({synthetic.objects[k], synthetic.poses[k], int(k + 1)});
  return w;
}

SimWorld rebuild_sim_world(const Scene& scene) {
  const std::string what = "rebuild_sim_world: scene '" + scene.name + "'";
  if (scene.source != "synthetic")
    fail(what, " has source '", scene.source,
         "': only synthetic scenes carry the object geometry a physics trial needs");
  if (scene.object_info.empty() || !scene.has_ground_truth()) fail(what, " lists no objects");
  for (const SceneObject& o : scene.object_info)
    if (o.seed == 0 || o.family == "user_mesh" || o.family.rfind("mesh:", 0) == 0)
      fail(what, ": object ", o.label, " ('", o.family,
           "') is not procedural (no generator seed), so it cannot be rebuilt; run the trial "
           "on the scene in memory (xg.sim.synthetic) instead");
  // object_info.seed = mix64(2 * object_seed + test) with object_seed = scene_seed * 64 + k.
  const uint64_t pre = unmix64(scene.object_info[0].seed);
  const Split split = (pre & 1) ? Split::Test : Split::Train;
  const uint64_t scene_seed = (pre >> 1) / 64;
  SyntheticSceneOptions o;
  o.split = split;
  o.seed = scene_seed;
  o.render_camera = false;
  o.view.rows = scene.rows();
  o.view.cols = scene.cols();
  o.view.m_per_px = scene.m_per_px;
  std::vector<int> tries = {3, 1, 2};
  for (int n = 4; n <= 20; ++n) tries.push_back(n);
  for (int max_objects : tries) {
    o.max_objects = max_objects;
    SyntheticScene s = generate_scene(o);
    if (s.scene.object_info.size() != scene.object_info.size()) continue;
    bool same = true;
    for (size_t k = 0; k < scene.object_info.size(); ++k)
      same = same && s.scene.object_info[k].seed == scene.object_info[k].seed &&
             s.scene.object_info[k].family == scene.object_info[k].family;
    if (!same || label_agreement(s.scene.objects, scene.objects) < 0.995) continue;
    SimWorld w = sim_world(s);
    w.scene = scene;  // the scene as saved (its name, and the heights the grasp saw)
    return w;
  }
  fail(what, " does not match a regenerated synthetic scene (split ", split_name(split), ", seed ",
       scene_seed, ", ", scene.cols(), " x ", scene.rows(), " px at ", scene.m_per_px * 1000,
       " mm/px): it was made with options that cannot be recovered");
}

}  // namespace xg
