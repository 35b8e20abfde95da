#include "core/model/aligned_awp.h"

#include <algorithm>

#include "core/common/error.h"
#include "core/label/rule.h"

namespace xg::aligned {

namespace F = torch::nn::functional;

std::vector<float> scene_channels(const Scene& scene) {
  const int rows = scene.rows(), cols = scene.cols();
  const size_t plane = size_t(rows) * cols;
  std::vector<float> out(kSceneChannels * plane, 0.f);
  for (int v = 0; v < rows; ++v)
    for (int u = 0; u < cols; ++u) {
      const size_t k = size_t(v) * cols + u;
      const cv::Vec3b p = scene.rgb.at<cv::Vec3b>(v, u);
      for (int ch = 0; ch < 3; ++ch) out[size_t(ch) * plane + k] = p[ch] / 255.f;
      if (scene.valid.at<uint8_t>(v, u)) {
        const float h = scene.height.at<float>(v, u) / float(kHeightUnitM);
        out[3 * plane + k] = std::clamp(h, 0.f, 20.f);
        out[4 * plane + k] = 1.f;
      }
    }
  return out;
}

int64_t GripperIndex::entries() const {
  return mask_pixel.numel() + finger_pixel.numel() + union_pixel.numel();
}

GripperIndex gripper_index(const Atlas& atlas) {
  const int n = atlas.size(), c = (n - 1) / 2;
  if (atlas.finger_count() < 1 || atlas.finger_count() > kMaxFingers)
    fail("aligned::gripper_index: '", atlas.gripper_name(), "' has ", atlas.finger_count(),
         " fingers; the aligned AWP takes 1 to ", kMaxFingers);
  const double to_tolerance = atlas.m_per_px() * 1000.0 / kStabilityToleranceMm;
  std::vector<int64_t> mask_pixel, mask_action, finger_pixel, finger_row, union_pixel, union_action;
  std::vector<float> union_dx, union_dy;
  // Pixels (x, y) of `b` not in `before` (all of b without one), by their set bits.
  auto each_new = [&](const Bitmap& b, const Bitmap* before, auto&& take) {
    for (int y = 0; y < n; ++y)
      for (int w = 0; w < b.words_per_row(); ++w) {
        uint64_t bits = b.row(y)[w] & (before ? ~before->row(y)[w] : ~0ULL);
        // __builtin_ctzll: xg_model builds as C++17, which has no std::countr_zero.
        for (; bits; bits &= bits - 1) take(w * 64 + __builtin_ctzll(bits), y);
      }
  };
  for (int i = 0; i < kNumAngles; ++i)
    for (int j = 0; j < kNumWidths; ++j) {
      const int64_t a = i * kNumWidths + j;
      each_new(atlas.mask(i, j), nullptr, [&](int x, int y) {
        mask_pixel.push_back(int64_t(y) * n + x);
        mask_action.push_back(a);
      });
      for (int k = 0; k < atlas.finger_count(); ++k)
        each_new(atlas.finger_path(k, i, j), j ? &atlas.finger_path(k, i, j - 1) : nullptr,
                 [&](int x, int y) {
                   finger_pixel.push_back(int64_t(y) * n + x);
                   finger_row.push_back(a * kMaxFingers + k);
                 });
      each_new(atlas.path(i, j), j ? &atlas.path(i, j - 1) : nullptr, [&](int x, int y) {
        union_pixel.push_back(int64_t(y) * n + x);
        union_action.push_back(a);
        union_dx.push_back(float((x - c) * to_tolerance));
        union_dy.push_back(float((c - y) * to_tolerance));
      });
    }
  auto longs = [](const std::vector<int64_t>& v) { return torch::tensor(v, torch::kLong); };
  auto floats = [](const std::vector<float>& v) { return torch::tensor(v, torch::kFloat32); };
  GripperIndex g;
  g.size = n;
  g.fingers = atlas.finger_count();
  g.mask_pixel = longs(mask_pixel);
  g.mask_action = longs(mask_action);
  g.finger_pixel = longs(finger_pixel);
  g.finger_row = longs(finger_row);
  g.union_pixel = longs(union_pixel);
  g.union_action = longs(union_action);
  g.union_dx = floats(union_dx);
  g.union_dy = floats(union_dy);
  return g;
}

namespace {

// out[row[e]] += weight[e] * values[pixel[e]] for every entry e, values (N, C) -> (rows, C), and
// its gradient the same gather run backwards. Plain loops: torch's index_select and index_add
// cost 30 ns an entry here, these about 1 (the AWP sums 0.2 to 1 million entries per point).
struct GatherSum : torch::autograd::Function<GatherSum> {
  // The index tensors come by pointer: only `values` is a variable of the function (an undefined
  // tensor among its inputs is an error in LibTorch 1.13).
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& values,
                               const torch::Tensor* pixel, const torch::Tensor* row,
                               const torch::Tensor* weight, int64_t rows) {
    auto v = values.contiguous();
    ctx->saved_data["pixel"] = *pixel;
    ctx->saved_data["row"] = *row;
    ctx->saved_data["weighted"] = weight != nullptr;
    if (weight) ctx->saved_data["weight"] = *weight;
    ctx->saved_data["n"] = v.size(0);
    auto out = torch::zeros({rows, v.size(1)}, v.options());
    run(v.data_ptr<float>(), out.data_ptr<float>(), *pixel, *row, weight, v.size(1), false);
    return out;
  }
  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    auto g = grads[0].contiguous();
    auto grad_values = torch::zeros({ctx->saved_data["n"].toInt(), g.size(1)}, g.options());
    const torch::Tensor pixel = ctx->saved_data["pixel"].toTensor();
    const torch::Tensor row = ctx->saved_data["row"].toTensor();
    torch::Tensor weight;
    if (ctx->saved_data["weighted"].toBool()) weight = ctx->saved_data["weight"].toTensor();
    run(grad_values.data_ptr<float>(), g.data_ptr<float>(), pixel, row,
        weight.defined() ? &weight : nullptr, g.size(1), true);
    return {grad_values, torch::Tensor(), torch::Tensor(), torch::Tensor(), torch::Tensor()};
  }
  // Forward: out[row] += w * values[pixel]; backward (reverse): values[pixel] += w * out[row].
  static void run(float* values, float* out, const torch::Tensor& pixel, const torch::Tensor& row,
                  const torch::Tensor* weight, int64_t channels, bool reverse) {
    const int64_t* p = pixel.data_ptr<int64_t>();
    const int64_t* r = row.data_ptr<int64_t>();
    const float* w = weight ? weight->data_ptr<float>() : nullptr;
    const int64_t n = pixel.numel();
    auto span = [&](int64_t begin, int64_t end) {
      for (int64_t e = begin; e < end; ++e) {
        const float scale = w ? w[e] : 1.f;
        float* from = reverse ? out + r[e] * channels : values + p[e] * channels;
        float* to = reverse ? values + p[e] * channels : out + r[e] * channels;
        for (int64_t c = 0; c < channels; ++c) to[c] += scale * from[c];
      }
    };
    if (reverse) return span(0, n);  // many entries share a pixel: one thread
    // Forward: a row's entries are adjacent, so they are summed in registers and stored once,
    // in the same order (the same floats) as the plain loop.
    auto rows_span = [&](int64_t begin, int64_t end) {
      if (channels == 1 && w) return forward_rows<1, true>(values, out, p, r, w, begin, end);
      if (channels == 1) return forward_rows<1, false>(values, out, p, r, w, begin, end);
      if (channels == 2 && !w) return forward_rows<2, false>(values, out, p, r, w, begin, end);
      span(begin, end);
    };
    // Forward, on torch's threads: entries come grouped by row (rows never decrease), so spans
    // cut where the row changes write disjoint rows.
    const int64_t parts = std::max<int64_t>(1, std::min<int64_t>(at::get_num_threads(), n / 4096));
    std::vector<int64_t> cut{0};
    for (int64_t k = 1; k < parts; ++k) {
      int64_t e = std::max(cut.back(), n * k / parts);
      while (e > 0 && e < n && r[e] == r[e - 1]) ++e;
      cut.push_back(e);
    }
    cut.push_back(n);
    at::parallel_for(0, parts, 1, [&](int64_t a, int64_t b) {
      for (int64_t k = a; k < b; ++k) rows_span(cut[size_t(k)], cut[size_t(k) + 1]);
    });
  }
  template <int C, bool Weighted>
  static void forward_rows(const float* values, float* out, const int64_t* p, const int64_t* r,
                           const float* w, int64_t begin, int64_t end) {
    for (int64_t e = begin; e < end;) {
      const int64_t row = r[e];
      float acc[C] = {};
      for (; e < end && r[e] == row; ++e) {
        const float scale = Weighted ? w[e] : 1.f;
        const float* from = values + p[e] * C;
        for (int c = 0; c < C; ++c) acc[c] += scale * from[c];
      }
      float* to = out + row * C;
      for (int c = 0; c < C; ++c) to[c] += acc[c];
    }
  }
};

torch::Tensor gather_sum(const torch::Tensor& values, const torch::Tensor& pixel,
                         const torch::Tensor& row, const torch::Tensor* weight, int64_t rows) {
  return GatherSum::apply(values, &pixel, &row, weight, rows);
}

}  // namespace

ActionSums action_sums(const torch::Tensor& occ, const torch::Tensor& tgt, const GripperIndex& g) {
  TORCH_CHECK(occ.dim() == 2 && occ.size(0) == g.size && occ.size(1) == g.size &&
                  tgt.sizes() == occ.sizes(),
              "aligned::action_sums: needs occ and tgt of ", g.size, " x ", g.size, ", got ",
              occ.sizes(), " and ", tgt.sizes());
  TORCH_CHECK(occ.scalar_type() == torch::kFloat32 && tgt.scalar_type() == torch::kFloat32,
              "aligned::action_sums: needs float maps");
  const auto both = torch::stack({occ.reshape({-1}), tgt.reshape({-1})}, 1);  // (n^2, 2)
  const auto t = tgt.reshape({-1, 1});
  ActionSums s;
  s.mask = gather_sum(both, g.mask_pixel, g.mask_action, nullptr, kNumActions);
  s.finger = gather_sum(both, g.finger_pixel, g.finger_row, nullptr, kNumActions * kMaxFingers)
                 .reshape({kNumAngles, kNumWidths, kMaxFingers, 2})
                 .cumsum(1)
                 .reshape({kNumActions, kMaxFingers, 2})
                 .slice(1, 0, g.fingers);
  s.path = torch::cat({gather_sum(t, g.union_pixel, g.union_action, nullptr, kNumActions),
                       gather_sum(t, g.union_pixel, g.union_action, &g.union_dx, kNumActions),
                       gather_sum(t, g.union_pixel, g.union_action, &g.union_dy, kNumActions)},
                      1)
               .reshape({kNumAngles, kNumWidths, 3})
               .cumsum(1)
               .reshape({kNumActions, 3});
  return s;
}

torch::Tensor action_features(const ActionSums& s, int fingers, const std::string& channels) {
  if (channels != "both" && channels != "mask" && channels != "path")
    fail("aligned::action_features: channels must be both, mask or path, got '", channels, "'");
  const auto contact = s.finger.select(2, 1);  // (864, fingers): tgt on each finger's path
  const auto touch = s.finger.select(2, 0);    // occ on each finger's path
  const auto mass = s.path.select(1, 0);
  // Offset of the contact centroid from the grasp point, in R3 tolerances (the +1 keeps it
  // finite, and near 0, where the path meets nothing).
  const auto offset =
      (s.path.slice(1, 1, 3).pow(2).sum(1) + 1e-8).sqrt().div(mass + 1).clamp_max(4);
  const auto width =
      torch::arange(kNumActions, torch::kLong).remainder(kNumWidths).to(torch::kFloat32) /
      double(kNumWidths - 1);
  const auto finger_share = torch::full({kNumActions}, fingers / double(kMaxFingers));
  auto f = torch::stack(
      {torch::log1p(s.mask.select(1, 0)), torch::log1p(s.mask.select(1, 1)),
       torch::log1p(std::get<0>(contact.min(1))), torch::log1p(contact.mean(1)),
       torch::log1p(std::get<0>(contact.max(1))), torch::log1p(std::get<0>(touch.min(1))),
       torch::log1p(mass), offset, width, finger_share},
      1);
  if (channels == "both") return f;
  // Columns 0-1 come from the mask, 2-7 from the paths.
  auto keep = torch::ones({kFeatureCount});
  if (channels == "mask") keep.slice(0, 2, 8).zero_();
  if (channels == "path") keep.slice(0, 0, 2).zero_();
  return f * keep.unsqueeze(0);
}

AlignedAwpImpl::AlignedAwpImpl() {
  auto conv = [](int in, int out, int k, int dilation) {
    return torch::nn::Conv2d(
        torch::nn::Conv2dOptions(in, out, k).padding(dilation * (k / 2)).dilation(dilation));
  };
  c1 = register_module("c1", conv(kSceneChannels, 16, 3, 1));
  c2 = register_module("c2", conv(16, 16, 3, 2));
  c3 = register_module("c3", conv(16, 16, 3, 4));
  f1 = register_module("f1", conv(kSceneChannels + 16, 16, 1, 1));
  f2 = register_module("f2", conv(16, 1 + kInstanceDim, 1, 1));
  // The head's dense layers as 1x1 convolutions: the same maps, on oneDNN rather than the
  // generic BLAS (5 ms against 1 for the 864 actions here).
  l1 = register_module("l1", conv(kFeatureCount, 64, 1, 1));
  l2 = register_module("l2", conv(64, 64, 1, 1));
  l3 = register_module("l3", conv(64, kEmbeddingDim, 1, 1));
}

torch::Tensor AlignedAwpImpl::scene_maps(const torch::Tensor& x) {
  // Context at 3 mm (receptive field 45 mm), detail at 1.5 mm from the pixel itself.
  auto h = F::avg_pool2d(x, F::AvgPool2dFuncOptions(2).ceil_mode(true));
  h = torch::relu(c3(torch::relu(c2(torch::relu(c1(h))))));
  h = F::interpolate(h, F::InterpolateFuncOptions()
                            .size(std::vector<int64_t>{x.size(2), x.size(3)})
                            .mode(torch::kBilinear)
                            .align_corners(false));
  return f2(torch::relu(f1(torch::cat({x, h}, 1))));
}

std::pair<torch::Tensor, torch::Tensor> AlignedAwpImpl::around(const torch::Tensor& maps, int u,
                                                               int v, int size) const {
  TORCH_CHECK(maps.dim() == 4 && maps.size(1) == 1 + kInstanceDim && u >= 0 && v >= 0 &&
                  u < maps.size(3) && v < maps.size(2) && size % 2 == 1,
              "aligned::around: point (", u, ", ", v, ") and size ", size, " on maps ",
              maps.sizes());
  const int r = (size - 1) / 2;
  const int rows = int(maps.size(2)), cols = int(maps.size(3));
  // The part of the crop inside the scene, then zero beyond it: nothing there is an object, so
  // nothing there is the target. Only the crop is computed and padded, not the whole maps.
  const int y0 = std::max(0, v - r), y1 = std::min(rows, v + r + 1);
  const int x0 = std::max(0, u - r), x1 = std::min(cols, u + r + 1);
  const auto inside = maps.select(0, 0).slice(1, y0, y1).slice(2, x0, x1);
  const auto pad = [&](const torch::Tensor& t) {
    return F::pad(t,
                  F::PadFuncOptions({x0 - (u - r), u + r + 1 - x1, y0 - (v - r), v + r + 1 - y1}));
  };
  const auto occ_crop = pad(torch::sigmoid(inside.slice(0, 0, 1))).squeeze(0);
  const auto z_crop = pad(inside.slice(0, 1));
  const auto z_point =
      maps.select(0, 0).slice(0, 1).select(1, v).select(1, u).reshape({kInstanceDim, 1, 1});
  const auto tgt = occ_crop * torch::exp(-(z_crop - z_point).pow(2).sum(0));
  return {occ_crop, tgt};
}

torch::Tensor AlignedAwpImpl::head(const torch::Tensor& features) {
  // (A, F) -> (A, F, 1, 1) -> (A, 128, 1, 1) -> (A, 128).
  auto x = features.reshape({features.size(0), features.size(1), 1, 1});
  x = l3(torch::relu(l2(torch::relu(l1(x))))).flatten(1);
  return F::normalize(x, F::NormalizeFuncOptions().dim(1));
}

torch::Tensor AlignedAwpImpl::embed(const torch::Tensor& maps, int u, int v, const GripperIndex& g,
                                    const std::string& channels) {
  auto [occ, tgt] = around(maps, u, v, g.size);
  return head(action_features(action_sums(occ, tgt, g), g.fingers, channels));
}

}  // namespace xg::aligned
