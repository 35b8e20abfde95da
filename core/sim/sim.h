#pragma once
// Physics trials in MuJoCo: does a planar grasp actually lift the object?
//
// A trial builds one MuJoCo model (MJCF text compiled by the MuJoCo 2.2 C API) from
//   - the objects of a SimWorld, each a free body made of its convex parts (boxes, cylinders,
//     spheres, capsules and ellipsoids as MuJoCo primitives, prisms and user meshes as their
//     convex hulls), its mass density x volume (the exact volume of the union of the parts), on
//     a table (the plane z = 0);
//   - a gripper (SpecGripper): a hand carriage on three slide joints (x, y, z in the hand frame,
//     position servos) turned by the grasp angle, and one pad body per finger on a slide joint
//     (linear closing law: along the finger's closing direction) or a hinge (rotary law: about
//     its pivot), each pad the finger's pad polygon extruded along the approach axis. The
//     spec's one opening s drives all fingers (joint couplings), as the closing law says; each
//     finger pushes with a force limit (force control). A UrdfGripper's fingers are their fingertip
//     bands (the atlas footprint) extruded the same way, each on a slide along the straight
//     line its band travels from open to closed (exact for prismatic jaws, a chord for linkages).
// and runs the top-down grasp: the hand waits above the scene, descends to the grasp height,
// closes until contact and the force limit, lifts, holds, shakes. Success: the target object
// ends at least `success_lift_m` above where it rested and is still touched by a finger.
//
// Frames and units: the scene's world frame (core/scene/scene.h: x = image right, y = image up,
// z up, table at z = 0); metres, radians, seconds, kilograms, newtons. The grasp angle θ turns
// the gripper's +x from world +x towards world +y (image right towards image up), as the atlas.
//
// Deterministic: the same world, gripper, grasp and options give the same result on every run
// (one model and one mjData per trial, nothing shared). run_trials runs trials on all cores.
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <memory>
#include <string>
#include <vector>

#include "core/gripper/gripper.h"
#include "core/objects/object.h"
#include "core/scene/scene.h"
#include "core/scene/synthetic.h"

namespace xg {

// One object where it lies: world_from_object maps the object frame (core/objects/object.h) to
// the world. `label` is its value in the scene's object label map (1, 2, ...).
struct SimBody {
  Object object;
  Eigen::Isometry3d world_from_object = Eigen::Isometry3d::Identity();
  int label = 0;
};

// What a trial needs from a scene: the canonical view (resolution, heights, labels: grasp pixels
// become world points through it) and the objects' geometry and poses.
struct SimWorld {
  Scene scene;
  std::vector<SimBody> bodies;
};

// The world of a synthetic scene (exact geometry and poses).
SimWorld sim_world(const SyntheticScene& synthetic);

// The world of a saved synthetic scene (a scene folder holds each object's family and generator
// seed, not its pose): finds the split and scene seed from the first object's seed, regenerates
// the scene at the saved size and resolution (max_objects 3, the default, else 1..20) and
// accepts it when the objects and the label map agree (>= 99.5 % of pixels). Throws xg::Error
// naming the scene when it has no procedural objects (RGB-D, clouds, datasets, user meshes) or
// no regeneration matches.
SimWorld rebuild_sim_world(const Scene& scene);

// A planar grasp: the gripper centre at scene pixel (u, v), angle θ (radians, see above) and the
// finger opening it starts from (metres, W between the contact faces, in [w_min, w_max]).
struct SimGrasp {
  double u_px = 0;
  double v_px = 0;
  double angle_rad = 0;
  double width_m = 0;
};

// The grasp of action (angle index i, width index j) at (u, v): θ = 5° i, width W_g(j).
SimGrasp sim_grasp(const Gripper& gripper, double u_px, double v_px, int angle_index,
                   int width_index);

struct SimOptions {
  // Physics.
  double timestep_s = 0.002;
  bool elliptic_cones = true;  // friction cones: elliptic (accurate) or pyramidal (cheaper)
  bool multi_ccd = true;       // several contact points between convex meshes (MuJoCo multiccd)
  int solver_iterations = 50;
  double density_kg_m3 = 500;          // object density (mass = density x volume)
  double friction = 1.0;               // sliding friction, pads against objects
  double torsional_friction_m = 0.01;  // pads: torsional friction (MuJoCo condim 4), metres
  double table_friction = 0.5;         // sliding friction, objects against the table
  double finger_force_n = 40;          // closing force of each finger (force control)
  double finger_speed_m_s = 0.2;       // free closing speed (sets the finger joint damping)
  bool couple_fingers = true;          // one opening s for all fingers (the spec's closing law)
  double hand_mass_kg = 0.8;           // palm; each finger pad weighs finger_mass_kg
  double finger_mass_kg = 0.05;
  double hand_stiffness_n_m = 4000;  // hand position servos (critically damped)
  double contact_dmin = 0.99;        // contact impedance (MuJoCo solimp) at no penetration...
  double contact_dmax = 0.999;       // ...and at 1 mm: near 1 = hard contacts
  double contact_time_s = 0.01;      // contact stiffness of pads and objects (MuJoCo solref
                                     // time constant; >= 2 timesteps)
  double descent_stop_n = 10;        // the descent stops when objects push the hand up harder
  // Geometry of the gripper beyond its spec: the pads are extruded this high from the
  // fingertips; a palm plate sits on top of them.
  double finger_length_m = 0.10;
  double palm_thickness_m = 0.02;
  // Motion.
  double clearance_m = 0.002;   // fingertips stop this far above the table at the lowest...
  double palm_margin_m = 0.01;  // ...and the palm at least this far above the highest point
                                // within the gripper's reach (taller objects are grasped
                                // finger_length - palm_margin below their top)
  double approach_m = 0.03;     // start this far above that highest point
  double settle_s = 0.1;        // objects settle before the hand moves
  double descend_speed_m_s = 0.3;
  double close_s = 0.35;
  double lift_m = 0.10;
  double lift_s = 0.5;
  double hold_s = 1.0;
  double shake_amplitude_m = 0.01;  // along the hand's x and y
  double shake_hz = 3;
  int shake_cycles = 1;  // per axis
  double success_lift_m = 0.05;
  // Frames: a perspective render (core/render, OSMesa) after each phase; with
  // frame_interval_s > 0 also every that many seconds of simulated time.
  bool frames = false;
  double frame_interval_s = 0;
  int frame_width_px = 320;
  int frame_height_px = 240;
};

// Throws xg::Error naming the field when an option is out of range (e.g. a timestep <= 0).
void validate(const SimOptions& options);

struct SimResult {
  bool success = false;
  std::string outcome;         // "held", "not touched", "slipped during lift", "dropped in shake"
  int target_label = 0;        // the object the grasp was for (under the grasp point, else the
                               // nearest to it)
  double rest_height_m = 0;    // target's centre of mass z after settling
  double object_height_m = 0;  // ... at the end of the trial
  double lift_m = 0;           // object_height_m - rest_height_m
  double held_lift_m = 0;      // lift at the end of the hold, before the shake
  // The other objects: how many there are, and the farthest any of their centres of mass moved
  // between settling and the end of the trial (a clutter grasp should leave them in place).
  int others = 0;
  double others_moved_m = 0;
  int contacts = 0;              // finger-target contact points when the fingers have closed
  int fingers_touching = 0;      // fingers touching the target then
  int contacts_end = 0;          // finger-target contact points at the end
  double grasp_height_m = 0;     // fingertip height the hand descended to
  bool descent_blocked = false;  // it stopped early, landing on an object
  double sim_time_s = 0;         // simulated time (trials that fail early stop early)
  int steps = 0;
  double build_ms = 0;                    // wall time: model compile...
  double run_ms = 0;                      // ...and simulation
  std::vector<cv::Mat> frames;            // CV_8UC3 BGR, when options.frames
  std::vector<std::string> frame_labels;  // phase of each frame
};

// Runs one trial. Throws xg::Error naming the function and the value for a grasp outside the
// scene, a width outside [w_min, w_max], a gripper with no fingers (or one that is neither a
// spec nor a URDF gripper, or a URDF finger that does not move), an empty world, an object part
// with no triangles or a degenerate convex hull, or a simulation that becomes unstable.
SimResult run_trial(const SimWorld& world, const Gripper& gripper, const SimGrasp& grasp,
                    const SimOptions& options = {});

// The MJCF text run_trial compiles (for inspection and for `xgrasp sim --mjcf`).
std::string trial_mjcf(const SimWorld& world, const Gripper& gripper, const SimGrasp& grasp,
                       const SimOptions& options = {});

struct SimJob {
  std::shared_ptr<const SimWorld> world;
  GripperPtr gripper;
  SimGrasp grasp;
};

struct SimJobResult {
  bool ok = false;    // false: the trial raised an error (counted as a failed grasp by callers)
  std::string error;  // its message
  SimResult result;
};

// Runs every job, `threads` at a time (0 = all cores), each on its own model and data; the
// result order follows the jobs. A job that throws gives ok = false and the rest carry on.
std::vector<SimJobResult> run_trials(const std::vector<SimJob>& jobs,
                                     const SimOptions& options = {}, int threads = 0);

}  // namespace xg
