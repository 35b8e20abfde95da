// The Python module `xgrasp` (pybind11): the C++ API (api/xgrasp/xgrasp.h) with NumPy arrays in
// and out. Images are H x W x 3 uint8 RGB (or H x W for masks), depth and height H x W float32
// metres, poses dicts of lists. Errors are xgrasp.Error (a RuntimeError) with the C++ message.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>

#include "xgrasp/xgrasp.h"

namespace py = pybind11;

void bind_soak(py::module_& m);  // python/soak_module.cpp

namespace {

using U8Array = py::array_t<uint8_t, py::array::c_style | py::array::forcecast>;
using F32Array = py::array_t<float, py::array::c_style | py::array::forcecast>;

py::array image_to_numpy(const xgrasp::Image& img) {
  std::vector<py::ssize_t> shape = {img.rows, img.cols};
  if (img.channels != 1) shape.push_back(img.channels);
  py::array_t<uint8_t> out(shape);
  std::memcpy(out.mutable_data(), img.data.data(), img.data.size());
  return out;
}

xgrasp::Image numpy_to_rgb(const U8Array& a, const char* what) {
  if (a.ndim() != 3 || a.shape(2) != 3)
    throw xgrasp::Error(std::string(what) + ": expected an H x W x 3 uint8 RGB array, got " +
                        std::to_string(a.ndim()) + " dimensions");
  xgrasp::Image img;
  img.rows = int(a.shape(0));
  img.cols = int(a.shape(1));
  img.channels = 3;
  img.data.assign(a.data(), a.data() + a.size());
  return img;
}

xgrasp::Image numpy_to_image(const U8Array& a, const char* what) {
  if (a.ndim() != 2 && !(a.ndim() == 3 && (a.shape(2) == 1 || a.shape(2) == 3 || a.shape(2) == 4)))
    throw xgrasp::Error(std::string(what) + ": expected an H x W or H x W x {1,3,4} uint8 array");
  xgrasp::Image img;
  img.rows = int(a.shape(0));
  img.cols = int(a.shape(1));
  img.channels = a.ndim() == 2 ? 1 : int(a.shape(2));
  img.data.assign(a.data(), a.data() + a.size());
  return img;
}

py::array float_to_numpy(const xgrasp::FloatImage& img) {
  py::array_t<float> out({py::ssize_t(img.rows), py::ssize_t(img.cols)});
  std::memcpy(out.mutable_data(), img.data.data(), img.data.size() * sizeof(float));
  return out;
}

xgrasp::FloatImage numpy_to_float(const F32Array& a, const char* what) {
  if (a.ndim() != 2)
    throw xgrasp::Error(std::string(what) + ": expected an H x W float32 array (metres)");
  xgrasp::FloatImage img;
  img.rows = int(a.shape(0));
  img.cols = int(a.shape(1));
  img.data.assign(a.data(), a.data() + a.size());
  return img;
}

py::dict pose_to_dict(const xgrasp::Pose& p) {
  py::dict d;
  d["position_m"] = p.position_m;
  d["orientation_xyzw"] = p.orientation_xyzw;
  d["approach"] = p.approach;
  d["closing"] = p.closing;
  return d;
}

xgrasp::Transform matrix_to_transform(
    const py::array_t<double, py::array::c_style | py::array::forcecast>& m) {
  if (m.ndim() != 2 || m.shape(0) != 4 || m.shape(1) != 4)
    throw xgrasp::Error("Scene.from_rgbd: table_from_camera must be a 4 x 4 array");
  xgrasp::Transform t{};
  std::memcpy(t.data(), m.data(), sizeof(double) * 16);
  return t;
}

xgrasp::SceneOptions scene_options(const std::string& workspace,
                                   std::optional<std::array<double, 2>> size_m,
                                   std::array<double, 2> centre_m) {
  xgrasp::SceneOptions o;
  o.workspace = size_m && workspace == "default" ? "size" : workspace;
  if (size_m) o.size_m = *size_m;
  o.centre_m = centre_m;
  return o;
}

}  // namespace

PYBIND11_MODULE(xgrasp, m) {
  m.doc() =
      "xgrasp: gripper-aware planar grasp detection. Metres, radians, pixels (u right, v down); "
      "images are NumPy arrays (RGB uint8, depth float32 metres).\n\n"
      "Threads: a Predictor, a Gripper and a Scene may be shared between threads. Loading "
      "(Gripper.load, Scene.load, Scene.synthetic, Predictor.load), Predictor.predict, "
      "check_grasp, run_trial, draw_grasp, Gripper.atlas_sheet and Scene.save release the GIL, so "
      "threads calling them run in parallel; each gets what it would get alone. The returned "
      "arrays and Prediction / Grasp objects are plain values owned by the caller.";
  py::register_exception<xgrasp::Error>(m, "Error", PyExc_RuntimeError);
  m.def("version", &xgrasp::version, "The library's version.");
  m.def("home", &xgrasp::home, "The folder scripts, grippers and models come from.");

  m.def(
      "load_rgbd",
      [](const std::string& rgb, const std::string& depth, const std::string& camera) {
        xgrasp::RgbdFrame f = xgrasp::load_rgbd(rgb, depth, camera);
        py::object pose = py::none();
        if (f.table_from_camera) {
          py::array_t<double> t({4, 4});
          std::memcpy(t.mutable_data(), f.table_from_camera->data(), sizeof(double) * 16);
          pose = t;
        }
        const xgrasp::Intrinsics& k = f.intrinsics;
        return py::make_tuple(image_to_numpy(f.rgb), float_to_numpy(f.depth),
                              py::make_tuple(k.fx, k.fy, k.cx, k.cy), pose);
      },
      py::arg("rgb"), py::arg("depth"), py::arg("camera"),
      "Reads a capture: (rgb H x W x 3 uint8, depth H x W float32 metres, (fx, fy, cx, cy), "
      "table_from_camera 4 x 4 or None), what Scene.from_rgbd takes.");

  py::class_<xgrasp::Gripper>(m, "Gripper",
                              "A gripper and its two-channel atlas (72 x 12 actions).")
      .def_static("load", &xgrasp::Gripper::load, py::arg("name_or_path"),
                  py::call_guard<py::gil_scoped_release>(),
                  "A shipped gripper by name, or a spec / URDF sidecar .lua file.")
      .def_property_readonly("name", &xgrasp::Gripper::name)
      .def_property_readonly("fingers", &xgrasp::Gripper::fingers)
      .def_property_readonly("min_width_m", &xgrasp::Gripper::min_width_m)
      .def_property_readonly("max_width_m", &xgrasp::Gripper::max_width_m)
      .def("width_m", &xgrasp::Gripper::width_m, py::arg("width_index"))
      .def_static("angle_rad", &xgrasp::Gripper::angle_rad, py::arg("angle_index"))
      .def(
          "atlas",
          [](const xgrasp::Gripper& g) {
            // (72, 12, 2, S, S) uint8: channel 0 the fingertip mask, 1 the closing path.
            const int S = g.atlas_size();
            py::array_t<uint8_t> out({72, 12, 2, S, S});
            uint8_t* dst = out.mutable_data();
            const size_t plane = size_t(S) * S;
            for (int i = 0; i < 72; ++i)
              for (int j = 0; j < 12; ++j) {
                const xgrasp::Image mask = g.atlas_mask(i, j), path = g.atlas_path(i, j);
                uint8_t* at = dst + (size_t(i) * 12 + j) * 2 * plane;
                std::memcpy(at, mask.data.data(), plane);
                std::memcpy(at + plane, path.data.data(), plane);
              }
            return out;
          },
          "The atlas as a (72, 12, 2, S, S) uint8 array: [i, j, 0] the fingertip mask and "
          "[i, j, 1] the closing path of angle 5°·i and width index j, 0 or 255, centred on the "
          "grasp point, 1.5 mm per pixel.")
      .def(
          "atlas_sheet",
          [](const xgrasp::Gripper& g) {
            xgrasp::Image sheet;
            {
              py::gil_scoped_release release;
              sheet = g.atlas_sheet();
            }
            return image_to_numpy(sheet);
          },
          "The atlas contact sheet as an RGB image.");

  py::class_<xgrasp::Scene>(m, "Scene", "The canonical top-down scene (224 x 224 at 1.5 mm).")
      .def_static(
          "from_rgbd",
          [](const U8Array& rgb, const F32Array& depth, std::array<double, 4> fx_fy_cx_cy,
             std::optional<py::array_t<double, py::array::c_style | py::array::forcecast>>
                 table_from_camera,
             const std::string& workspace, std::optional<std::array<double, 2>> size_m,
             std::array<double, 2> centre_m) {
            xgrasp::Image img = numpy_to_rgb(rgb, "Scene.from_rgbd");
            xgrasp::Intrinsics k{fx_fy_cx_cy[0], fx_fy_cx_cy[1], fx_fy_cx_cy[2],
                                 fx_fy_cx_cy[3], img.cols,       img.rows};
            std::optional<xgrasp::Transform> pose;
            if (table_from_camera) pose = matrix_to_transform(*table_from_camera);
            return xgrasp::Scene::from_rgbd(img, numpy_to_float(depth, "Scene.from_rgbd"), k, pose,
                                            scene_options(workspace, size_m, centre_m));
          },
          py::arg("rgb"), py::arg("depth"), py::arg("intrinsics"),
          py::arg("table_from_camera") = py::none(), py::arg("workspace") = "default",
          py::arg("size_m") = py::none(), py::arg("centre_m") = std::array<double, 2>{0, 0},
          "RGB (H x W x 3 uint8), depth (H x W float32 metres, 0 = missing), intrinsics (fx, fy, "
          "cx, cy) and optionally the camera's 4 x 4 pose in the table frame. The workspace: "
          "\"default\" (224 x 224 px at 1.5 mm centred on centre_m; with size_m = (x, y) metres "
          "that size instead) or \"auto\" (fitted to the measured support region).")
      .def_static(
          "from_views",
          [](const py::list& views, const std::string& workspace,
             std::optional<std::array<double, 2>> size_m, std::array<double, 2> centre_m) {
            std::vector<xgrasp::RgbdFrame> frames;
            for (const py::handle& v : views) {
              const py::tuple t = py::reinterpret_borrow<py::tuple>(v);
              if (t.size() != 4)
                throw xgrasp::Error(
                    "Scene.from_views: each view must be (rgb, depth, (fx, fy, cx, cy), "
                    "table_from_camera), as load_rgbd returns");
              xgrasp::RgbdFrame f;
              f.rgb = numpy_to_rgb(t[0].cast<U8Array>(), "Scene.from_views");
              f.depth = numpy_to_float(t[1].cast<F32Array>(), "Scene.from_views");
              const auto k = t[2].cast<std::array<double, 4>>();
              f.intrinsics = {k[0], k[1], k[2], k[3], f.rgb.cols, f.rgb.rows};
              if (!t[3].is_none())
                f.table_from_camera = matrix_to_transform(
                    t[3].cast<py::array_t<double, py::array::c_style | py::array::forcecast>>());
              frames.push_back(std::move(f));
            }
            return xgrasp::Scene::from_views(frames, scene_options(workspace, size_m, centre_m));
          },
          py::arg("views"), py::arg("workspace") = "default", py::arg("size_m") = py::none(),
          py::arg("centre_m") = std::array<double, 2>{0, 0},
          "Several cameras, one scene: views is a list of (rgb, depth, (fx, fy, cx, cy), "
          "table_from_camera) as load_rgbd returns, each with its pose when there are several; "
          "the height map is the highest surface any camera measured. workspace as from_rgbd "
          "(\"auto\" covers the union of the views' support regions).")
      .def_static(
          "from_cloud",
          [](const F32Array& points, std::optional<U8Array> colors) {
            if (points.ndim() != 2 || points.shape(1) != 3)
              throw xgrasp::Error("Scene.from_cloud: points must be N x 3 float32 (metres)");
            xgrasp::Cloud c;
            const float* p = points.data();
            for (py::ssize_t k = 0; k < points.shape(0); ++k)
              c.points.push_back({p[3 * k], p[3 * k + 1], p[3 * k + 2]});
            if (colors) {
              if (colors->ndim() != 2 || colors->shape(1) != 3 ||
                  colors->shape(0) != points.shape(0))
                throw xgrasp::Error("Scene.from_cloud: colors must be N x 3 uint8 (RGB)");
              const uint8_t* q = colors->data();
              for (py::ssize_t k = 0; k < colors->shape(0); ++k)
                c.colors.push_back({q[3 * k], q[3 * k + 1], q[3 * k + 2]});
            }
            c.width = int(c.points.size());
            return xgrasp::Scene::from_cloud(c);
          },
          py::arg("points"), py::arg("colors") = py::none(),
          "A camera-frame cloud (N x 3 float32 metres, optional N x 3 uint8 RGB).")
      .def_static("from_cloud_file", &xgrasp::Scene::from_cloud_file, py::arg("path"),
                  py::call_guard<py::gil_scoped_release>())
      .def_static("synthetic", &xgrasp::Scene::synthetic, py::arg("seed"),
                  py::arg("max_objects") = 3, py::call_guard<py::gil_scoped_release>())
      .def_static("load", &xgrasp::Scene::load, py::arg("dir"),
                  py::call_guard<py::gil_scoped_release>())
      .def("save", &xgrasp::Scene::save, py::arg("dir"), py::call_guard<py::gil_scoped_release>())
      .def_property_readonly(
          "workspace",
          [](const xgrasp::Scene& s) {
            py::dict d;
            d["method"] = s.workspace();
            d["size_m"] = s.workspace_size_m();
            d["centre_m"] = s.workspace_centre_m();
            d["views"] = s.views();
            return d;
          },
          "What the scene covers: {method: default|size|auto, size_m: (x, y), centre_m: (x, y) "
          "in the table frame, views: cameras fused}.")
      .def_property_readonly("rows", &xgrasp::Scene::rows)
      .def_property_readonly("cols", &xgrasp::Scene::cols)
      .def_property_readonly("metres_per_pixel", &xgrasp::Scene::metres_per_pixel)
      .def_property_readonly("has_camera", &xgrasp::Scene::has_camera)
      .def_property_readonly("has_ground_truth", &xgrasp::Scene::has_ground_truth)
      .def("rgb", [](const xgrasp::Scene& s) { return image_to_numpy(s.rgb()); })
      .def("height", [](const xgrasp::Scene& s) { return float_to_numpy(s.height()); });

  py::class_<xgrasp::Grasp>(m, "Grasp", "A predicted grasp and its poses.")
      .def(py::init<>())
      .def_readwrite("u", &xgrasp::Grasp::u)
      .def_readwrite("v", &xgrasp::Grasp::v)
      .def_readwrite("angle_index", &xgrasp::Grasp::angle_index)
      .def_readwrite("width_index", &xgrasp::Grasp::width_index)
      .def_readonly("angle_rad", &xgrasp::Grasp::angle_rad)
      .def_readonly("width_m", &xgrasp::Grasp::width_m)
      .def_readonly("score", &xgrasp::Grasp::score)
      .def_readonly("lift_confidence", &xgrasp::Grasp::lift_confidence)
      .def_property_readonly("pose_table",
                             [](const xgrasp::Grasp& g) { return pose_to_dict(g.pose_table); })
      .def_property_readonly("pose_camera",
                             [](const xgrasp::Grasp& g) -> py::object {
                               if (!g.pose_camera) return py::none();
                               return pose_to_dict(*g.pose_camera);
                             })
      .def("__repr__", [](const xgrasp::Grasp& g) {
        return "<xgrasp.Grasp (" + std::to_string(g.u) + ", " + std::to_string(g.v) + ") angle " +
               std::to_string(g.angle_index) + " width " + std::to_string(g.width_index) + ">";
      });

  py::class_<xgrasp::Prediction>(m, "Prediction")
      .def_readonly("method", &xgrasp::Prediction::method)
      .def_readonly("feasible", &xgrasp::Prediction::feasible)
      .def_readonly("grasps", &xgrasp::Prediction::grasps)
      .def_readonly("ms", &xgrasp::Prediction::ms)
      .def_property_readonly("heatmap", [](const xgrasp::Prediction& p) -> py::object {
        if (p.heatmap.data.empty()) return py::none();
        return float_to_numpy(p.heatmap);
      });

  py::class_<xgrasp::Predictor>(m, "Predictor")
      .def_static("load", &xgrasp::Predictor::load, py::arg("method") = "search",
                  py::arg("model_dir") = "", py::call_guard<py::gil_scoped_release>(),
                  "search (default), awp or truth; model_dir empty: the shipped model.")
      .def_property_readonly("method", &xgrasp::Predictor::method)
      .def(
          "predict",
          [](const xgrasp::Predictor& p, const xgrasp::Scene& s, const xgrasp::Gripper& g,
             int top_k) {
            xgrasp::PredictOptions o;
            o.top_k = top_k;
            py::gil_scoped_release release;
            return p.predict(s, g, o);
          },
          py::arg("scene"), py::arg("gripper"), py::arg("top_k") = 5);

  py::class_<xgrasp::RuleCheck>(m, "RuleCheck")
      .def_readonly("feasible", &xgrasp::RuleCheck::feasible)
      .def_readonly("quality", &xgrasp::RuleCheck::quality)
      .def_readonly("feasible_actions", &xgrasp::RuleCheck::feasible_actions)
      .def_readonly("target", &xgrasp::RuleCheck::target);
  m.def("check_grasp", &xgrasp::check_grasp, py::arg("scene"), py::arg("gripper"), py::arg("grasp"),
        py::call_guard<py::gil_scoped_release>(), "The graspability rule (R1-R3) for one grasp.");

  py::class_<xgrasp::TrialResult>(m, "TrialResult")
      .def_readonly("success", &xgrasp::TrialResult::success)
      .def_readonly("outcome", &xgrasp::TrialResult::outcome)
      .def_readonly("lift_m", &xgrasp::TrialResult::lift_m)
      .def_readonly("fingers_touching", &xgrasp::TrialResult::fingers_touching);
  m.def("run_trial", &xgrasp::run_trial, py::arg("scene"), py::arg("gripper"), py::arg("grasp"),
        py::call_guard<py::gil_scoped_release>(),
        "A MuJoCo physics trial of the grasp (synthetic scenes).");

  m.def(
      "draw_grasp",
      [](const xgrasp::Scene& s, const xgrasp::Gripper& g, const xgrasp::Prediction& p, int rank) {
        xgrasp::Image overlay;
        {
          py::gil_scoped_release release;
          overlay = xgrasp::draw_grasp(s, g, p, rank);
        }
        return image_to_numpy(overlay);
      },
      py::arg("scene"), py::arg("gripper"), py::arg("prediction"), py::arg("rank") = 0,
      "The overlay `xgrasp predict` saves (RGB array).");
  m.def(
      "draw_heatmap",
      [](const xgrasp::Scene& s, const xgrasp::Prediction& p) {
        return image_to_numpy(xgrasp::draw_heatmap(s, p));
      },
      py::arg("scene"), py::arg("prediction"));
  m.def(
      "save_png",
      [](const U8Array& image, const std::string& path) {
        xgrasp::save_png(numpy_to_image(image, "save_png"), path);
      },
      py::arg("image"), py::arg("path"), "Writes an RGB (or grey) uint8 array as PNG.");
  bind_soak(m);
}
