// Predicts a grasp for a gripper and prints it as a robot would use it.
//
//   predict_grasp [GRIPPER] [--rgb RGB.png --depth DEPTH.tiff --camera CAMERA.json] [--trial]
//
// Without a capture it uses a synthetic scene (seed 7). --trial also runs the grasp in MuJoCo
// (synthetic scenes only).
#include <xgrasp/xgrasp.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

int main(int argc, char** argv) {
  std::string gripper_name = "robotiq_2f_85-urdf", rgb, depth, camera;
  bool trial = false;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    auto value = [&]() -> std::string {
      if (k + 1 >= argc) {
        std::fprintf(stderr, "predict_grasp: %s expects a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++k];
    };
    if (a == "--rgb")
      rgb = value();
    else if (a == "--depth")
      depth = value();
    else if (a == "--camera")
      camera = value();
    else if (a == "--trial")
      trial = true;
    else
      gripper_name = a;
  }
  try {
    const xgrasp::Gripper gripper = xgrasp::Gripper::load(gripper_name);
    const xgrasp::Scene scene =
        depth.empty() ? xgrasp::Scene::synthetic(7)
                      : xgrasp::Scene::from_rgbd(xgrasp::load_rgbd(rgb, depth, camera));
    const xgrasp::Predictor predictor = xgrasp::Predictor::load();  // the shipped default
    const xgrasp::Prediction p = predictor.predict(scene, gripper);
    std::printf("xgrasp %s, gripper %s (%d fingers), method %s, %.0f ms\n",
                xgrasp::version().c_str(), gripper.name().c_str(), gripper.fingers(),
                p.method.c_str(), p.ms);
    if (!p.feasible) {
      std::printf("no feasible grasp\n");
      return 3;
    }
    const xgrasp::Grasp& g = p.grasps[0];
    const auto& t = g.pose_table;
    std::printf("grasp: pixel (%d, %d), angle %.1f deg, width %.1f mm, score %.3f\n", g.u, g.v,
                g.angle_rad * 180 / M_PI, g.width_m * 1000, g.score);
    std::printf(
        "table frame: position (%.4f, %.4f, %.4f) m, orientation xyzw (%.4f, %.4f, %.4f, "
        "%.4f)\n",
        t.position_m[0], t.position_m[1], t.position_m[2], t.orientation_xyzw[0],
        t.orientation_xyzw[1], t.orientation_xyzw[2], t.orientation_xyzw[3]);
    if (g.pose_camera) {
      const auto& c = *g.pose_camera;
      std::printf("camera frame: position (%.4f, %.4f, %.4f) m\n", c.position_m[0], c.position_m[1],
                  c.position_m[2]);
    }
    if (scene.has_ground_truth()) {
      const xgrasp::RuleCheck rule = xgrasp::check_grasp(scene, gripper, g);
      std::printf("rule on the true objects: %s (quality %.2f, %d feasible actions)\n",
                  rule.feasible ? "feasible" : "infeasible", rule.quality, rule.feasible_actions);
    }
    if (trial) {
      const xgrasp::TrialResult r = xgrasp::run_trial(scene, gripper, g);
      std::printf("physics trial: %s (%s, lifted %.3f m)\n", r.success ? "success" : "failure",
                  r.outcome.c_str(), r.lift_m);
    }
    return 0;
  } catch (const xgrasp::Error& e) {
    std::fprintf(stderr, "predict_grasp: %s\n", e.what());
    return 1;
  }
}
