// Physics trials: the sanity list of issue 6 on real MuJoCo physics.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/common/error.h"
#include "core/gripper/spec_gripper.h"
#include "core/gripper/urdf_gripper.h"
#include "core/objects/primitives.h"
#include "core/objects/rest_pose.h"
#include "core/render/scene_renderer.h"
#include "core/sim/sim.h"
#include "tests/test_util.h"

namespace xg {

namespace {

constexpr double kPi = std::numbers::pi;

// A parallel gripper opening 0-100 mm with 20 x 12 mm pads (linear law, the spec defaults).
GripperPtr parallel_gripper(double w_max_mm = 100) {
  GripperSpec s;
  s.name = "test-parallel";
  s.source = "test fixture";
  s.w_min_mm = 0;
  s.w_max_mm = w_max_mm;
  s.band_mm = 20;
  for (double side : {1.0, -1.0}) {
    FingerSpec f;
    f.name = side > 0 ? "right" : "left";
    f.root_mm = {side * w_max_mm / 2, 0};
    f.pad_polygon_mm = rectangle_pad(20, 12);
    s.fingers.push_back(f);
  }
  return std::make_shared<SpecGripper>(s);
}

// Two fingers on pivots (rotary law): each turns 40 degrees about a pivot behind it.
GripperPtr rotary_gripper() {
  GripperSpec s;
  s.name = "test-rotary";
  s.source = "test fixture";
  s.w_min_mm = 10;
  s.w_max_mm = 90;
  s.band_mm = 20;
  for (double side : {1.0, -1.0}) {
    FingerSpec f;
    f.name = side > 0 ? "right" : "left";
    f.law = ClosingLaw::kRotary;
    f.root_mm = {side * 45, 0};
    f.pivot_mm = {side * 45, 60};
    f.sweep_deg = -side * 40;  // the right finger swings clockwise, towards -x
    f.pad_polygon_mm = rectangle_pad(18, 10);
    s.fingers.push_back(f);
  }
  return std::make_shared<SpecGripper>(s);
}

Object box_object(const Eigen::Vector3d& half) {
  Object obj;
  obj.name = "box";
  obj.family = "box";
  obj.parts.push_back(make_box(half, Eigen::Isometry3d::Identity()));
  finalize_object(obj);
  return obj;
}

// One object on its natural base at (x, y), turned by yaw, seen by the canonical top-down view.
SimWorld world_of(const Object& obj, double yaw = 0, Eigen::Vector2d at = {0, 0}) {
  Eigen::Isometry3d pose = rest_on_natural_base(obj, yaw);
  pose.pretranslate(Eigen::Vector3d(at.x(), at.y(), 0));
  RenderItem item;
  for (const auto& v : obj.mesh().vertices) item.mesh.vertices.push_back(pose * v);
  item.colour = {40, 60, 200};
  item.label = 1;
  SimWorld w;
  w.scene = render_top_down({item});
  w.scene.source = "synthetic";
  w.scene.name = "test";
  w.scene.object_info.push_back({1, obj.family, false, 0});
  w.bodies.push_back({obj, pose, 1});
  return w;
}

// Several objects, each on its natural base at its (x, y), labels 1, 2, ... in order.
SimWorld world_of_many(const std::vector<std::pair<Object, Eigen::Vector2d>>& objects) {
  SimWorld w;
  std::vector<RenderItem> items;
  for (size_t k = 0; k < objects.size(); ++k) {
    const auto& [obj, at] = objects[k];
    Eigen::Isometry3d pose = rest_on_natural_base(obj, 0);
    pose.pretranslate(Eigen::Vector3d(at.x(), at.y(), 0));
    RenderItem item;
    for (const auto& v : obj.mesh().vertices) item.mesh.vertices.push_back(pose * v);
    item.colour = {40, 60, 200};
    item.label = int(k + 1);
    items.push_back(item);
    w.bodies.push_back({obj, pose, int(k + 1)});
  }
  w.scene = render_top_down(items);
  w.scene.source = "synthetic";
  w.scene.name = "test";
  for (size_t k = 0; k < objects.size(); ++k)
    w.scene.object_info.push_back({int(k + 1), objects[k].first.family, false, 0});
  return w;
}

// Scene pixel of world point (x, y).
Eigen::Vector2d px(const SimWorld& w, double x, double y) {
  return w.scene.world_to_pixel(x, y);
}

SimGrasp grasp_at(const SimWorld& w, double x, double y, double angle_deg, double width_m) {
  const Eigen::Vector2d p = px(w, x, y);
  return {p.x(), p.y(), angle_deg * kPi / 180, width_m};
}

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

// A gripper that has no fingers (what a broken URDF sidecar could produce).
class NoFingers : public Gripper {
 public:
  NoFingers() {
    name_ = "no-fingers";
    w_max_m_ = 0.1;
  }
  int finger_count() const override { return 0; }
  std::string kind() const override { return "spec"; }
  double reach_m() const override { return 0.05; }
  double max_speed_m() const override { return 0.05; }
  void rasterize_fingers(double, const FootprintGrid&, std::vector<Bitmap>&) const override {}
  uint64_t content_hash() const override { return 1; }
};

}  // namespace

TEST(Sim, CentredParallelGraspLiftsASmallBox) {
  const SimWorld w = world_of(box_object({0.02, 0.015, 0.015}));
  const GripperPtr g = parallel_gripper();
  const SimResult r = run_trial(w, *g, grasp_at(w, 0, 0, 0, 0.07));
  EXPECT_TRUE(r.success) << r.outcome;
  EXPECT_EQ(r.outcome, "held");
  EXPECT_EQ(r.target_label, 1);
  EXPECT_NEAR(r.rest_height_m, 0.015, 0.002);  // the box's centre rests at half its height
  EXPECT_GT(r.lift_m, 0.08);                   // it went up with the 10 cm lift
  EXPECT_GT(r.held_lift_m, 0.08);
  EXPECT_EQ(r.fingers_touching, 2);
  EXPECT_GE(r.contacts, 2);
  EXPECT_GE(r.contacts_end, 2);
  EXPECT_NEAR(r.grasp_height_m, SimOptions{}.clearance_m, 1e-9);  // a low box: down to the table
}

TEST(Sim, TheOtherObjectsDisplacementIsMeasured) {
  const GripperPtr g = parallel_gripper();
  // Alone: no other object.
  const SimWorld alone = world_of(box_object({0.02, 0.015, 0.015}));
  const SimResult one = run_trial(alone, *g, grasp_at(alone, 0, 0, 0, 0.07));
  EXPECT_EQ(one.others, 0);
  EXPECT_EQ(one.others_moved_m, 0);
  // A neighbour well clear of the fingers stays where it was.
  const SimWorld apart = world_of_many(
      {{box_object({0.02, 0.015, 0.015}), {0, 0}}, {box_object({0.015, 0.015, 0.015}), {0, 0.08}}});
  const SimResult clear = run_trial(apart, *g, grasp_at(apart, 0, 0, 0, 0.07));
  EXPECT_TRUE(clear.success) << clear.outcome;
  EXPECT_EQ(clear.target_label, 1);
  EXPECT_EQ(clear.others, 1);
  EXPECT_LT(clear.others_moved_m, 0.002);
  // A small neighbour inside one finger's sweep is pushed against the target and lifted with
  // it: the grasp disturbs it by far more than the 2 cm a clutter trial allows.
  const SimWorld beside = world_of_many({{box_object({0.02, 0.015, 0.015}), {0, 0}},
                                         {box_object({0.006, 0.006, 0.006}), {0.032, 0}}});
  const SimResult pushed = run_trial(beside, *g, grasp_at(beside, 0, 0, 0, 0.085));
  EXPECT_EQ(pushed.target_label, 1);
  EXPECT_EQ(pushed.others, 1);
  EXPECT_GT(pushed.others_moved_m, 0.02) << pushed.outcome;  // squeezed in and lifted with it
}

TEST(Sim, ACrowdedTableKeepsEveryContact) {
  // 48 small cubes around the target, each resting on the table with four contacts: more contacts
  // than a fixed buffer of 150 holds. The fingers' contacts must still count, and the grasp
  // lifts the box as it does alone.
  std::vector<std::pair<Object, Eigen::Vector2d>> crowd = {
      {box_object({0.02, 0.015, 0.015}), {0, 0}}};
  for (int k = 0; k < 48; ++k)
    crowd.push_back(
        {box_object({0.004, 0.004, 0.004}),
         {-0.14 + 0.04 * (k % 8), k < 24 ? -0.12 + 0.02 * (k / 8) : 0.08 + 0.02 * ((k - 24) / 8)}});
  const SimWorld w = world_of_many(crowd);
  const GripperPtr g = parallel_gripper();
  const SimResult r = run_trial(w, *g, grasp_at(w, 0, 0, 0, 0.07));
  EXPECT_TRUE(r.success) << r.outcome;
  EXPECT_GT(r.fingers_touching, 0);
  EXPECT_EQ(r.others, 48);
  EXPECT_LT(r.others_moved_m, 0.002);
}

TEST(Sim, TurnedBoxIsGraspedAcrossItsNarrowSide) {
  // The box's long side along world y; a grasp at 90 degrees closes along y (its long side,
  // 80 mm: fits in 100 mm), at 0 degrees across its 30 mm: both lift it.
  const SimWorld w = world_of(box_object({0.04, 0.015, 0.02}), kPi / 2);
  const GripperPtr g = parallel_gripper();
  EXPECT_TRUE(run_trial(w, *g, grasp_at(w, 0, 0, 0, 0.06)).success);
  EXPECT_TRUE(run_trial(w, *g, grasp_at(w, 0, 0, 90, 0.1)).success);
}

TEST(Sim, FingersClosingBesideTheObjectFail) {
  const SimWorld w = world_of(box_object({0.02, 0.015, 0.015}));
  const GripperPtr g = parallel_gripper();
  // 60 mm beside the box (along y): the fingers close on air.
  const SimResult r = run_trial(w, *g, grasp_at(w, 0, 0.06, 0, 0.07));
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.outcome, "not touched");
  EXPECT_EQ(r.contacts, 0);
  EXPECT_LT(std::abs(r.lift_m), 0.005);
}

TEST(Sim, AGraspAtTheSmallestWidthRunsAndFails) {
  // Width w_min (here 0): the fingers start fully closed, and their joints must still compile.
  const SimWorld w = world_of(box_object({0.02, 0.015, 0.015}));
  const GripperPtr g = parallel_gripper();
  SimResult r;
  ASSERT_NO_THROW(r = run_trial(w, *g, grasp_at(w, 0, 0, 0, 0.0)));
  EXPECT_FALSE(r.success) << r.outcome;
}

TEST(Sim, BoxWiderThanWmaxCannotBeGraspedAcrossItsWidth) {
  // 140 mm wide, 40 mm deep: the 100 mm gripper fails across x (the pads land on the box), but
  // succeeds across its 40 mm depth (the same box, so the failure is about the width).
  const SimWorld w = world_of(box_object({0.07, 0.02, 0.02}));
  const GripperPtr g = parallel_gripper(100);
  const SimResult across = run_trial(w, *g, grasp_at(w, 0, 0, 0, 0.1));
  EXPECT_FALSE(across.success) << across.outcome;
  EXPECT_LT(across.lift_m, 0.05);
  EXPECT_TRUE(across.descent_blocked);  // the pads landed on the box's top (40 mm high)
  EXPECT_GT(across.grasp_height_m, 0.035);
  const SimResult depth = run_trial(w, *g, grasp_at(w, 0, 0, 90, 0.07));
  EXPECT_TRUE(depth.success) << depth.outcome;
}

TEST(Sim, OffCentreGraspOnALongObjectIsReportedAsPhysicsDecides) {
  // A 190 mm bar: grasped across at its middle it lifts level; grasped 80 mm from its centre of
  // mass the pads hold it by friction against a large torque. Whichever way MuJoCo decides, the
  // report must agree with where the bar ended up.
  const SimWorld w = world_of(box_object({0.095, 0.01, 0.01}));
  const GripperPtr g = parallel_gripper();
  const SimResult centre = run_trial(w, *g, grasp_at(w, 0, 0, 90, 0.05));
  EXPECT_TRUE(centre.success) << centre.outcome;
  const SimResult off = run_trial(w, *g, grasp_at(w, 0.08, 0, 90, 0.05));
  EXPECT_GT(off.contacts, 0);  // the pads did reach the bar
  EXPECT_EQ(off.success, off.outcome == "held");
  EXPECT_EQ(off.success, off.lift_m >= SimOptions{}.success_lift_m && off.contacts_end > 0);
  if (off.success) {
    EXPECT_GE(off.held_lift_m, SimOptions{}.success_lift_m);
  } else {
    EXPECT_LT(std::min(off.held_lift_m, off.lift_m), SimOptions{}.success_lift_m + 1e-9);
  }
  // The centre of mass of a bar held off-centre hangs lower than when held at its middle.
  if (off.success) {
    EXPECT_LT(off.object_height_m, centre.object_height_m);
  }
  std::printf("off-centre bar: %s, lift %.3f m (centred: %.3f m)\n", off.outcome.c_str(),
              off.lift_m, centre.lift_m);
}

TEST(Sim, SameTrialTwiceGivesTheSameOutcome) {
  const SimWorld w = world_of(box_object({0.03, 0.02, 0.025}), 0.3, {0.01, -0.02});
  const GripperPtr g = parallel_gripper();
  const SimGrasp grasp = grasp_at(w, 0.012, -0.018, 20, 0.08);
  const SimResult a = run_trial(w, *g, grasp);
  const SimResult b = run_trial(w, *g, grasp);
  EXPECT_EQ(a.success, b.success);
  EXPECT_EQ(a.outcome, b.outcome);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.contacts, b.contacts);
  EXPECT_EQ(a.object_height_m, b.object_height_m);  // bit for bit
  // In parallel, on other threads, the same again.
  auto world = std::make_shared<SimWorld>(w);
  std::vector<SimJob> jobs(4, SimJob{world, g, grasp});
  for (const SimJobResult& r : run_trials(jobs, {}, 2)) {
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_EQ(r.result.object_height_m, a.object_height_m);
    EXPECT_EQ(r.result.steps, a.steps);
  }
}

TEST(Sim, RotaryFingersFollowTheirClosingLaw) {
  const SimWorld w = world_of(box_object({0.02, 0.02, 0.02}));
  const GripperPtr g = rotary_gripper();
  const SimResult r = run_trial(w, *g, grasp_at(w, 0, 0, 0, 0.08));
  EXPECT_TRUE(r.success) << r.outcome;
  EXPECT_EQ(r.fingers_touching, 2);
}

TEST(Sim, UrdfGripperFingersSlideAlongTheirTravel) {
  // The Franka hand from its URDF (shared/grippers-urdf): the finger links become convex pads
  // that slide as the prismatic joints move them; a centred grasp lifts a small box.
  UrdfSidecar sc;
  sc.name = "franka-urdf-test";
  sc.source = "test";
  sc.urdf_path = test::shared_dir() + "/grippers-urdf/franka/model.urdf";
  sc.closing_joints["panda_finger_joint1"] = {0.04, 0.0};
  sc.approach = {0, 0, 1};
  sc.closing_axis = {0, 1, 0};
  sc.w_min_mm = 0;
  sc.w_max_mm = 80;
  sc.band_mm = 10;
  const GripperPtr g = UrdfGripper::load(sc);
  const SimWorld w = world_of(box_object({0.02, 0.015, 0.015}));
  const SimResult r = run_trial(w, *g, grasp_at(w, 0, 0, 0, 0.07));
  EXPECT_TRUE(r.success) << r.outcome;
  EXPECT_EQ(r.fingers_touching, 2);
  // Beside the box the same grasp touches nothing.
  EXPECT_EQ(run_trial(w, *g, grasp_at(w, 0, 0.06, 0, 0.07)).outcome, "not touched");
}

TEST(Sim, ProceduralObjectsOfEveryShapeRestWhereTheyWere) {
  // Each object settles on the table without jumping or sinking: the model matches the geometry
  // (primitive parts and convex meshes in the right place, masses from the density).
  SyntheticSceneOptions o;
  o.split = Split::Test;
  o.render_camera = false;
  o.max_objects = 3;
  o.multi_fraction = 1;
  for (uint64_t seed : {3, 4}) {
    o.seed = seed;
    const SimWorld w = sim_world(generate_scene(o));
    ASSERT_GE(w.bodies.size(), 2u);
    const GripperPtr g = parallel_gripper();
    // A grasp far from every object: only settling happens near them.
    SimOptions so;
    so.hold_s = 0;
    const SimResult r = run_trial(w, *g, {0, 0, 0, 0.05}, so);
    const SimBody& b = w.bodies[size_t(r.target_label - 1)];
    const double z0 = (b.world_from_object * b.object.com).z();
    EXPECT_NEAR(r.rest_height_m, z0, 0.003) << b.object.name;
  }
}

TEST(Sim, RebuildsASavedSyntheticScene) {
  SyntheticSceneOptions o;
  o.split = Split::Test;
  o.seed = 17;
  o.render_camera = false;
  const SyntheticScene s = generate_scene(o);
  const SimWorld w = rebuild_sim_world(s.scene);
  ASSERT_EQ(w.bodies.size(), s.objects.size());
  for (size_t k = 0; k < s.objects.size(); ++k) {
    EXPECT_EQ(w.bodies[k].object.name, s.objects[k].name);
    EXPECT_TRUE(w.bodies[k].world_from_object.isApprox(s.poses[k], 1e-12));
  }
  Scene other = s.scene;
  other.source = "rgbd";
  EXPECT_TRUE(test::contains(error_of([&] { rebuild_sim_world(other); }), "source 'rgbd'"));
  other = s.scene;
  other.object_info[0].seed ^= 1;  // no synthetic scene has this object
  EXPECT_TRUE(test::contains(error_of([&] { rebuild_sim_world(other); }), "does not match"));
}

TEST(Sim, FramesShowTheTrial) {
  const SimWorld w = world_of(box_object({0.02, 0.015, 0.015}));
  const GripperPtr g = parallel_gripper();
  SimOptions o;
  o.frames = true;
  const SimResult r = run_trial(w, *g, grasp_at(w, 0, 0, 0, 0.07), o);
  ASSERT_EQ(r.frames.size(), r.frame_labels.size());
  ASSERT_GE(r.frames.size(), 6u);
  EXPECT_EQ(r.frame_labels.front(), "start");
  EXPECT_EQ(r.frame_labels.back(), "end");
  for (const cv::Mat& f : r.frames) {
    EXPECT_EQ(f.cols, o.frame_width_px);
    EXPECT_EQ(f.rows, o.frame_height_px);
  }
  // The lifted box is not where it was: the first and last frames differ.
  cv::Mat diff;
  cv::absdiff(r.frames.front(), r.frames.back(), diff);
  EXPECT_GT(cv::countNonZero(diff.reshape(1)), 500);
}

TEST(Sim, BadInputIsAClearError) {
  const SimWorld w = world_of(box_object({0.02, 0.015, 0.015}));
  const GripperPtr g = parallel_gripper();
  const SimGrasp ok = grasp_at(w, 0, 0, 0, 0.07);
  SimGrasp out = ok;
  out.u_px = -40;
  std::string e = error_of([&] { run_trial(w, *g, out); });
  EXPECT_TRUE(test::contains(e, "run_trial: grasp point (-40,")) << e;
  EXPECT_TRUE(test::contains(e, "outside the 224 x 224 px scene")) << e;
  SimGrasp wide = ok;
  wide.width_m = 0.15;
  e = error_of([&] { run_trial(w, *g, wide); });
  EXPECT_TRUE(test::contains(e, "grasp width 150 mm is outside")) << e;
  e = error_of([&] { run_trial(w, NoFingers(), ok); });
  EXPECT_TRUE(test::contains(e, "gripper 'no-fingers' has 0 fingers")) << e;
  e = error_of([&] { sim_grasp(*g, 10, 10, 72, 0); });
  EXPECT_TRUE(test::contains(e, "sim_grasp: angle index 72")) << e;

  SimWorld empty = w;
  empty.bodies.clear();
  EXPECT_TRUE(test::contains(error_of([&] { run_trial(empty, *g, ok); }), "no objects"));
  // A mesh part with no triangles, and one whose points are all in a plane (no volume).
  SimWorld bad = w;
  Part flat;
  flat.shape = PartShape::Mesh;
  flat.convex = false;
  flat.mesh.vertices = {{0, 0, 0.01},       {0.02, 0, 0.01}, {0, 0.02, 0.01},
                        {0.02, 0.02, 0.01}, {0.02, 0, 0.01}, {0, 0.02, 0.01}};
  bad.bodies[0].object.parts.push_back(flat);
  e = error_of([&] { run_trial(bad, *g, ok); });
  EXPECT_TRUE(test::contains(e, "run_trial: object 'box' part 1 (mesh): degenerate convex hull"))
      << e;
  bad.bodies[0].object.parts.back().mesh.vertices.clear();
  e = error_of([&] { run_trial(bad, *g, ok); });
  EXPECT_TRUE(test::contains(e, "part 1 (mesh) has an empty mesh")) << e;
  SimOptions o;
  o.timestep_s = 0;
  e = error_of([&] { run_trial(w, *g, ok, o); });
  EXPECT_TRUE(test::contains(e, "SimOptions: timestep_s must be > 0, got 0")) << e;
}

TEST(Sim, AnOpenUserMeshIsGraspedByItsConvexHull) {
  // A box with its top face missing (open, not a closed manifold): the object keeps its
  // triangles, physics uses the convex hull, and the trial runs like any other.
  const Object closed = box_object({0.02, 0.015, 0.015});
  TriangleSoup open;
  const auto& v = closed.parts[0].mesh.vertices;
  for (size_t t = 0; t + 2 < v.size(); t += 3)
    if (!(v[t].z() > 0.029 && v[t + 1].z() > 0.029 && v[t + 2].z() > 0.029))
      open.vertices.insert(open.vertices.end(), {v[t], v[t + 1], v[t + 2]});
  ASSERT_LT(open.triangle_count(), closed.parts[0].mesh.triangle_count());
  const Object obj = object_from_mesh(open, "open-box", "test");
  const SimWorld w = world_of(obj);
  const SimResult r = run_trial(w, *parallel_gripper(), grasp_at(w, 0, 0, 0, 0.07));
  EXPECT_TRUE(r.success) << r.outcome;
}

TEST(Sim, AFailingTrialIsCountedAndTheRestCarryOn) {
  auto w = std::make_shared<SimWorld>(world_of(box_object({0.02, 0.015, 0.015})));
  const GripperPtr g = parallel_gripper();
  const SimGrasp ok = grasp_at(*w, 0, 0, 0, 0.07);
  SimGrasp outside = ok;
  outside.v_px = 1e4;
  const auto results = run_trials({{w, g, outside}, {w, g, ok}, {w, nullptr, ok}}, {}, 2);
  ASSERT_EQ(results.size(), 3u);
  EXPECT_FALSE(results[0].ok);
  EXPECT_TRUE(test::contains(results[0].error, "outside the 224 x 224 px scene"));
  ASSERT_TRUE(results[1].ok) << results[1].error;
  EXPECT_TRUE(results[1].result.success);
  EXPECT_FALSE(results[2].ok);
  EXPECT_TRUE(test::contains(results[2].error, "no gripper"));
}

}  // namespace xg
