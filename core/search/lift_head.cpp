#include "core/search/lift_head.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/common/error.h"
#include "core/io/atomic_file.h"

namespace xg {

namespace {

double clamp01(double x, double hi = 1) {
  return std::max(0.0, std::min(hi, x));
}

double sigmoid(double z) {
  if (z >= 0) return 1 / (1 + std::exp(-z));
  const double e = std::exp(z);
  return e / (1 + e);
}

}  // namespace

std::array<double, kLiftFeatures> lift_features(const HoldFeatures& h, int fingers,
                                                int width_index) {
  const double f = std::max(1, fingers);
  return {1.0,
          h.contacts > h.nested ? std::max(0.0, 1 - h.cone) : 1.0,
          h.force_closure ? 1.0 : 0.0,
          clamp01(h.pad_m * 1000 / 6),
          clamp01((h.depth_m * 1000 - 2) / 8),
          std::log(1 + std::max(0.0, h.torque_nm) / 0.05),
          clamp01(h.offset_m * 1000 / 20, 3),
          h.contacts / f,
          h.nested / f,
          h.score,
          width_index / 11.0,
          fingers == 2 ? 1.0 : 0.0};
}

double lift_confidence(const LiftHead& head, const HoldFeatures& h, int fingers, int width_index) {
  const auto x = lift_features(h, fingers, width_index);
  double z = 0;
  for (int k = 0; k < kLiftFeatures; ++k) z += head.weights[size_t(k)] * x[size_t(k)];
  const double p = sigmoid(z);
  if (head.calibration_x.empty()) return p;
  for (size_t k = 0; k < head.calibration_x.size(); ++k)
    if (p <= head.calibration_x[k]) return head.calibration_y[k];
  return head.calibration_y.back();
}

LiftHead read_lift_head(const std::string& path) {
  const std::string what = "read_lift_head '" + path + "'";
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_file(path, what));
  } catch (const nlohmann::json::exception& e) {
    fail(what, ": not JSON (", e.what(), ")");
  }
  if (!j.is_object() || j.value("format", std::string()) != "xgrasp-hold-head" ||
      !j.contains("version") || !j["version"].is_number_integer() || j["version"].get<int>() != 1)
    fail(what, ": not an xgrasp-hold-head file of version 1");
  LiftHead head;
  const auto& w = j.contains("weights") ? j["weights"] : nlohmann::json();
  if (!w.is_array() || w.size() != size_t(kLiftFeatures))
    fail(what, ": weights must be ", kLiftFeatures, " numbers");
  for (int k = 0; k < kLiftFeatures; ++k) {
    if (!w[size_t(k)].is_number() || !std::isfinite(w[size_t(k)].get<double>()))
      fail(what, ": weight ", k + 1, " is not a finite number");
    head.weights[size_t(k)] = w[size_t(k)].get<double>();
  }
  if (j.contains("calibration") && !j["calibration"].is_null()) {
    const auto& c = j["calibration"];
    const bool shaped = c.is_object() && c.contains("x") && c.contains("y") && c["x"].is_array() &&
                        c["y"].is_array() && c["x"].size() == c["y"].size() && !c["x"].empty();
    if (!shaped)
      fail(what, ": calibration must be a map {x = [...], y = [...]} of equal, non-zero lengths");
    for (size_t k = 0; k < c["x"].size(); ++k) {
      const auto &x = c["x"][k], &y = c["y"][k];
      if (!x.is_number() || !y.is_number() || !std::isfinite(x.get<double>()) ||
          !(y.get<double>() >= 0 && y.get<double>() <= 1))
        fail(what, ": calibration entry ", k + 1, " must be a finite x and a y in [0, 1]");
      if (k > 0 && x.get<double>() < head.calibration_x.back())
        fail(what, ": calibration x must not decrease (entry ", k + 1, ")");
      head.calibration_x.push_back(x.get<double>());
      head.calibration_y.push_back(y.get<double>());
    }
  }
  return head;
}

std::shared_ptr<const LiftHead> lift_head_of_model(const std::string& dir) {
  const std::string path = dir + "/hold.json";
  if (!std::filesystem::exists(path)) return nullptr;
  return std::make_shared<const LiftHead>(read_lift_head(path));
}

}  // namespace xg
