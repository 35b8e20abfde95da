// The scene network through OpenCV's DNN module (core/infer/scene_net_cv.h).
#include "core/infer/scene_net_cv.h"

#include <nlohmann/json.hpp>
#include <opencv2/dnn.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <mutex>

#include "core/common/error.h"
#include "core/io/model_folder.h"
#include "core/search/scene_net_io.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace xg {

struct SceneNetCv::Impl {
  std::mutex mutex;  // cv::dnn::Net::forward is not reentrant
  cv::dnn::Net net;
  std::string output;
};

SceneNetCv::~SceneNetCv() = default;

namespace {

// The network's graph, as SceneUNetImpl::forward runs it (core/model/scene_net.cpp), with the
// folded convolutions: each id is a layer's output.
class GraphBuilder {
 public:
  GraphBuilder(cv::dnn::Net& net, const std::vector<FoldedTensor>& t) : net_(net), tensors_(t) {}

  int conv(int in, size_t layer, bool relu) {
    const SceneNetLayer& l = kSceneNetLayers[layer];
    const FoldedTensor& w = tensors_[2 * layer];
    const FoldedTensor& b = tensors_[2 * layer + 1];
    cv::dnn::LayerParams p;
    p.set("kernel_size", l.kernel);
    p.set("pad", l.kernel / 2);
    p.set("stride", l.stride);
    p.set("num_output", l.out);
    p.set("bias_term", true);
    const int dims[] = {l.out, l.in, l.kernel, l.kernel};
    p.blobs.push_back(cv::Mat(4, dims, CV_32F, const_cast<float*>(w.values.data())).clone());
    p.blobs.push_back(cv::Mat(1, l.out, CV_32F, const_cast<float*>(b.values.data())).clone());
    const int id = add(l.name, "Convolution", p, {in});
    return relu ? add(std::string(l.name) + ".relu", "ReLU", {}, {id}) : id;
  }
  // Bilinear to the size of `like`, half-pixel centres (LibTorch's align_corners = false).
  int up_to(int x, int like, const std::string& name) {
    cv::dnn::LayerParams p;
    p.set("interpolation", "bilinear");
    p.set("align_corners", false);
    p.set("half_pixel_centers", true);
    return add(name, "Resize", p, {x, like});
  }
  int concat(int a, int b, const std::string& name) {
    cv::dnn::LayerParams p;
    p.set("axis", 1);
    return add(name, "Concat", p, {a, b});
  }
  int average_half(int in) {
    cv::dnn::LayerParams p;
    p.set("pool", "ave");
    p.set("kernel_size", 2);
    p.set("stride", 2);
    return add("half", "Pooling", p, {in});
  }
  int sigmoid(int in) { return add("maps", "Sigmoid", {}, {in}); }

 private:
  int add(const std::string& name, const char* type, cv::dnn::LayerParams p,
          const std::vector<int>& inputs) {
    p.name = name;
    p.type = type;
    const int id = net_.addLayer(name, type, p);
    for (size_t k = 0; k < inputs.size(); ++k) net_.connect(inputs[k], 0, id, int(k));
    return id;
  }
  cv::dnn::Net& net_;
  const std::vector<FoldedTensor>& tensors_;
};

}  // namespace

bool SceneNetCv::available(const std::string& dir) {
  try {
    const json j = read_model_meta(dir, "SceneNetCv::available");
    return j.contains("kind") && j["kind"].is_string() && j["kind"] == "scene_net" &&
           j.contains("inference") && j["inference"].is_object();
  } catch (const std::exception&) {  // unreadable or not a model: the loaders say why
    return false;
  }
}

std::shared_ptr<const SceneNetCv> SceneNetCv::load(const std::string& dir) {
  const char* who = "SceneNetCv::load";
  const std::string meta_path = (fs::path(dir) / "model.json").string();
  const json j = read_model_meta(dir, who);
  const std::string path = (fs::path(dir) / kSceneNetInferenceFile).string();
  double mm_per_px = 0;
  try {
    if (j.contains("kind") && !j["kind"].is_string())
      fail(who, ": '", meta_path, "': kind must be a string, got ", j["kind"].dump());
    const std::string kind = j.value("kind", "xgrasp");
    if (kind != "scene_net")
      fail(who, ": '", meta_path, "' has kind '", kind, "', expected 'scene_net'");
    if (!j.at("version").is_number_integer() || j.at("version").get<int>() != 1)
      fail(who, ": '", meta_path, "' has version ", j.at("version").dump(), ", this build reads 1");
    mm_per_px = j.at("mm_per_px").get<double>();
    if (!(mm_per_px > 0)) fail(who, ": '", meta_path, "': mm_per_px must be > 0");
    if (!j.contains("inference") || !j["inference"].is_object())
      fail(who, ": '", meta_path,
           "' records no folded weights (a folder saved before they existed: "
           "xg.predictor.write_inference(dir) adds them)");
  } catch (const json::exception& e) {
    fail(who, ": '", meta_path, "': ", e.what());
  }
  const std::string bytes = read_model_file(dir, j, "inference", kSceneNetInferenceFile, who);
  const std::vector<FoldedTensor> t = decode_folded(bytes, path);

  std::shared_ptr<SceneNetCv> out(new SceneNetCv);
  out->m_per_px_ = mm_per_px / 1000;
  out->impl_ = std::make_unique<Impl>();
  cv::dnn::Net& net = out->impl_->net;
  GraphBuilder g(net, t);
  const int in = 0;  // the network's input
  const int half = g.average_half(in);
  const int x0 = g.conv(half, 0, true), x1 = g.conv(x0, 1, true), x2 = g.conv(x1, 2, true);
  const int x3 = g.conv(x2, 3, true), x4 = g.conv(x3, 4, true);
  int y = g.conv(g.concat(g.up_to(x4, x3, "up3"), x3, "cat3"), 5, true);
  y = g.conv(g.concat(g.up_to(y, x2, "up2"), x2, "cat2"), 6, true);
  y = g.conv(g.concat(g.up_to(y, x1, "up1"), x1, "cat1"), 7, true);
  y = g.conv(g.concat(g.up_to(y, x0, "up0"), x0, "cat0"), 8, true);
  y = g.up_to(g.conv(y, 9, false), in, "up_full");
  y = g.conv(g.concat(y, in, "cat_full"), 10, true);
  g.sigmoid(g.conv(y, 11, false));
  net.setInputsNames({"scene"});
  net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  out->impl_->output = "maps";
  return out;
}

SceneMaps SceneNetCv::maps(const Scene& scene) const {
  check_network_scene(scene, m_per_px_, "SceneNetCv::maps");
  const auto t0 = std::chrono::steady_clock::now();
  if (needs_network_padding(scene)) {
    SceneMaps m = crop_maps(maps(network_padded(scene)), scene.rows(), scene.cols());
    m.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return m;
  }
  std::vector<float> channels = scene_net_channels(scene);
  const int rows = scene.rows(), cols = scene.cols();
  const int dims[] = {1, kSceneNetInputChannels, rows, cols};
  const cv::Mat input(4, dims, CV_32F, channels.data());
  cv::Mat out;
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->net.setInput(input, "scene");
    out = impl_->net.forward(impl_->output).clone();
  }
  SceneMaps m;
  cv::Mat* planes[3] = {&m.occupancy, &m.separation, &m.prior};
  for (int c = 0; c < 3; ++c)
    *planes[c] = cv::Mat(rows, cols, CV_32F, out.ptr<float>(0, c)).clone();
  m.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return m;
}

std::shared_ptr<Predictor> make_search_predictor_cv(const std::string& dir) {
  std::shared_ptr<const SceneNetCv> net = SceneNetCv::load(dir);
  const double m_per_px = net->m_per_px();
  return make_search_predictor([net](const Scene& s) { return net->maps(s); }, m_per_px);
}

}  // namespace xg
