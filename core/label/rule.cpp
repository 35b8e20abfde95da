#include "core/label/rule.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <map>

#include "core/common/error.h"

namespace xg {

int ActionSet::count() const {
  int n = 0;
  for (uint64_t w : bits) n += std::popcount(w);
  return n;
}

bool ActionSet::any() const {
  for (uint64_t w : bits)
    if (w) return true;
  return false;
}

double action_quality(const ActionSet& feasible, int i, int j) {
  if (!feasible.test(i, j)) return 0;
  // Distinct feasible width indices, ascending; rank of j among them (1-based).
  bool width_used[kNumWidths] = {};
  int size = 0;
  for (int a = 0; a < kNumAngles; ++a)
    for (int b = 0; b < kNumWidths; ++b)
      if (feasible.test(a, b)) {
        width_used[b] = true;
        ++size;
      }
  if (size == 1) return 1;
  int rank = 0;
  for (int b = 0; b <= j; ++b) rank += width_used[b];
  return 1.0 - double(rank - 1) / double(size - 1);
}

std::vector<float> action_qualities(const ActionSet& feasible) {
  std::vector<float> q(kNumActions, 0.f);
  int size = feasible.count();
  if (size == 0) return q;
  int rank_of[kNumWidths] = {};
  int rank = 0;
  for (int b = 0; b < kNumWidths; ++b) {
    bool used = false;
    for (int a = 0; a < kNumAngles && !used; ++a) used = feasible.test(a, b);
    if (used) rank_of[b] = ++rank;
  }
  for (int a = 0; a < kNumAngles; ++a)
    for (int b = 0; b < kNumWidths; ++b)
      if (feasible.test(a, b))
        q[size_t(a * kNumWidths + b)] =
            size == 1 ? 1.f : float(1.0 - double(rank_of[b] - 1) / double(size - 1));
  return q;
}

// ---------------------------------------------------------------------------------------------

ObjectPlanes::ObjectPlanes(const uint16_t* labels, int rows, int cols, int pad)
    : rows_(rows), cols_(cols), pad_(pad) {
  if (rows <= 0 || cols <= 0 || pad < 0) fail("ObjectPlanes: bad size ", cols, " x ", rows);
  stride_ = (cols + 2 * pad + 7) / 8 + 16;
  labels_.assign(labels, labels + size_t(rows) * cols);
  std::vector<uint16_t> present;
  for (uint16_t l : labels_)
    if (l) present.push_back(l);
  std::sort(present.begin(), present.end());
  present.erase(std::unique(present.begin(), present.end()), present.end());
  present_ = present;
  const size_t plane_bytes = size_t(rows + 2 * pad + 1) * size_t(stride_);
  planes_.assign(present.size() + 1, std::vector<uint8_t>(plane_bytes, 0));
  bboxes_.assign(present.size() + 1, {-1, -1, -1, -1});
  for (int v = 0; v < rows; ++v)
    for (int u = 0; u < cols; ++u) {
      uint16_t l = labels_[size_t(v) * cols + u];
      if (!l) continue;
      size_t p = size_t(std::lower_bound(present.begin(), present.end(), l) - present.begin()) + 1;
      for (size_t plane : {size_t(0), p}) {
        int x = u + pad;
        planes_[plane][size_t(v + pad) * stride_ + size_t(x >> 3)] |= uint8_t(1u << (x & 7));
        auto& b = bboxes_[plane];
        if (b[0] < 0) b = {u, v, u, v};
        b = {std::min(b[0], u), std::min(b[1], v), std::max(b[2], u), std::max(b[3], v)};
      }
    }
}

uint16_t ObjectPlanes::label_at(int u, int v) const {
  if (u < 0 || v < 0 || u >= cols_ || v >= rows_) return 0;
  return labels_[size_t(v) * cols_ + u];
}

int ObjectPlanes::plane_index(uint16_t label) const {
  if (label == 0) return 0;
  auto it = std::lower_bound(present_.begin(), present_.end(), label);
  return (it == present_.end() || *it != label) ? -1 : int(it - present_.begin()) + 1;
}

std::array<int, 4> ObjectPlanes::bbox(uint16_t label) const {
  int p = plane_index(label);
  return p < 0 ? std::array<int, 4>{-1, -1, -1, -1} : bboxes_[size_t(p)];
}

// ---------------------------------------------------------------------------------------------

namespace {

// Appends the 56-pixel chunks of `b` (relative to its centre) to `out`: each starts at the first
// set pixel not yet covered in its row.
void chunk_bitmap(const Bitmap& b, std::vector<RuleAtlas::Chunk>& out, int& radius) {
  const int c = (b.width() - 1) / 2, words = b.words_per_row();
  for (int y = 0; y < b.height(); ++y) {
    const uint64_t* row = b.row(y);
    int x = 0;
    while (x < b.width()) {
      // Next set pixel at or after x.
      int w = x >> 6;
      uint64_t bits = w < words ? row[w] & (~0ULL << (x & 63)) : 0;
      while (!bits && ++w < words) bits = row[w];
      if (!bits) break;
      x = (w << 6) + std::countr_zero(bits);
      // 56 pixels from x (two words straddled).
      uint64_t lo = row[x >> 6] >> (x & 63);
      if ((x & 63) && (x >> 6) + 1 < words) lo |= row[(x >> 6) + 1] << (64 - (x & 63));
      lo &= (1ULL << 56) - 1;
      int last = x + 63 - std::countl_zero(lo);
      out.push_back({int16_t(y - c), int16_t(x - c), lo});
      radius = std::max({radius, std::abs(y - c), std::abs(x - c), std::abs(last - c)});
      x += 56;
    }
  }
}

Bitmap minus(const Bitmap& a, const Bitmap* b) {
  if (!b) return a;
  Bitmap out = a;
  for (size_t k = 0; k < out.words().size(); ++k) out.words()[k] &= ~b->words()[k];
  return out;
}

// Σ of bit positions of w.
inline int bit_position_sum(uint64_t w) {
  return std::popcount(w & 0xAAAAAAAAAAAAAAAAULL) + 2 * std::popcount(w & 0xCCCCCCCCCCCCCCCCULL) +
         4 * std::popcount(w & 0xF0F0F0F0F0F0F0F0ULL) +
         8 * std::popcount(w & 0xFF00FF00FF00FF00ULL) +
         16 * std::popcount(w & 0xFFFF0000FFFF0000ULL) +
         32 * std::popcount(w & 0xFFFFFFFF00000000ULL);
}

}  // namespace

RuleAtlas::RuleAtlas(const Atlas& atlas) {
  fingers_ = atlas.finger_count();
  m_per_px_ = atlas.m_per_px();
  double tol_px = kStabilityToleranceMm / 1000.0 / m_per_px_;
  tolerance_px2_ = tol_px * tol_px;
  mask_.resize(kNumActions);
  union_delta_.resize(kNumActions);
  finger_delta_.resize(size_t(kNumActions) * fingers_);
  angle_bbox_.resize(kNumAngles);
  auto add = [&](const Bitmap& b) {
    Range r{uint32_t(chunks_.size()), 0};
    chunk_bitmap(b, chunks_, radius_);
    r.end = uint32_t(chunks_.size());
    return r;
  };
  for (int i = 0; i < kNumAngles; ++i) {
    // Per angle, in the order evaluate() reads them: finger increments, union increments, masks.
    for (int k = 0; k < fingers_; ++k)
      for (int j = 0; j < kNumWidths; ++j)
        finger_delta_[size_t(i * kNumWidths + j) * fingers_ + k] =
            add(minus(atlas.finger_path(k, i, j), j ? &atlas.finger_path(k, i, j - 1) : nullptr));
    for (int j = 0; j < kNumWidths; ++j)
      union_delta_[size_t(i * kNumWidths + j)] =
          add(minus(atlas.path(i, j), j ? &atlas.path(i, j - 1) : nullptr));
    // Mask chunks nearest the grasp point first: at points on an object those collide first.
    for (int j = 0; j < kNumWidths; ++j) {
      Range r = add(atlas.mask(i, j));
      std::stable_sort(
          chunks_.begin() + r.begin, chunks_.begin() + r.end, [](const Chunk& a, const Chunk& b) {
            auto d = [](const Chunk& c) {
              int mid = c.dx + (63 - std::countl_zero(c.bits) + std::countr_zero(c.bits)) / 2;
              return mid * mid + int(c.dy) * c.dy;
            };
            return d(a) < d(b);
          });
      mask_[size_t(i * kNumWidths + j)] = r;
    }
    // Bounding boxes of the widest paths (union and per finger), in offsets from the point.
    auto bbox_of = [&](auto range_of) {
      std::array<int16_t, 4> box{INT16_MAX, INT16_MAX, INT16_MIN, INT16_MIN};
      for (int j = 0; j < kNumWidths; ++j) {
        const Range r = range_of(j);
        for (uint32_t c = r.begin; c < r.end; ++c) {
          const Chunk& ch = chunks_[c];
          int last = ch.dx + 63 - std::countl_zero(ch.bits);
          box = {std::min<int16_t>(box[0], ch.dx), std::min<int16_t>(box[1], ch.dy),
                 std::max<int16_t>(box[2], int16_t(last)), std::max<int16_t>(box[3], ch.dy)};
        }
      }
      return box;
    };
    angle_bbox_[size_t(i)] =
        bbox_of([&](int j) { return union_delta_[size_t(i * kNumWidths + j)]; });
    for (int k = 0; k < fingers_; ++k)
      finger_bbox_.push_back(
          bbox_of([&](int j) { return finger_delta_[size_t(i * kNumWidths + j) * fingers_ + k]; }));
  }
}

// The part of a row-ordered chunk range whose rows (v + dy) fall within [v0, v1].
static inline std::pair<uint32_t, uint32_t> rows_within(const std::vector<RuleAtlas::Chunk>& chunks,
                                                        uint32_t begin, uint32_t end, int v, int v0,
                                                        int v1) {
  auto first = std::lower_bound(chunks.begin() + begin, chunks.begin() + end, v0 - v,
                                [](const RuleAtlas::Chunk& c, int dy) { return c.dy < dy; });
  auto last = std::upper_bound(first, chunks.begin() + end, v1 - v,
                               [](int dy, const RuleAtlas::Chunk& c) { return dy < c.dy; });
  return {uint32_t(first - chunks.begin()), uint32_t(last - chunks.begin())};
}

void RuleAtlas::evaluate_angle(int i, int u, int v, const ObjectPlanes::View& target_plane,
                               const ObjectPlanes::View& all_objects, const std::array<int, 4>& tb,
                               const std::array<int, 4>& ab, double tolerance_px2,
                               const OuterTarget& outer, int& last_failed, ActionSet& out) const {
  auto misses = [&](const std::array<int16_t, 4>& box) {
    return u + box[2] < tb[0] || u + box[0] > tb[2] || v + box[3] < tb[1] || v + box[1] > tb[3];
  };
  if (misses(angle_bbox_[size_t(i)])) return;  // no width reaches the target
  // R2, finger by finger: the first width at which the finger's path touches the target. One
  // finger that never does rules out the whole angle, so stop there.
  // Neighbouring angles fail alike: start with the finger that failed last time.
  int all_reach_at = 0;
  for (int n = 0; n < fingers_ && all_reach_at < kNumWidths; ++n) {
    const int k = (n + last_failed) % fingers_;
    int first = kNumWidths;
    if (!misses(finger_bbox_[size_t(i) * fingers_ + k])) {
      int contact = 0;
      for (int j = 0; j < kNumWidths && first == kNumWidths; ++j) {
        const Range r = finger_delta_[size_t(i * kNumWidths + j) * fingers_ + k];
        const auto [c0, c1] = rows_within(chunks_, r.begin, r.end, v, tb[1], tb[3]);
        for (uint32_t c = c0; c < c1; ++c) {
          const Chunk& ch = chunks_[c];
          if (u + ch.dx > tb[2] || u + ch.dx + 55 < tb[0]) continue;  // beside the target
          contact += std::popcount(ch.bits & target_plane.fetch(u + ch.dx, v + ch.dy));
          if (contact >= kMinContactPixels) {
            first = j;
            break;
          }
        }
      }
    }
    all_reach_at = std::max(all_reach_at, first);
    if (first == kNumWidths) last_failed = k;
  }
  if (all_reach_at >= kNumWidths) return;
  // R1 (the mask touches no object at all) for each width that R2 allows, early-exiting on
  // the first colliding chunk; R3 (centre of path ∩ target) only for widths that pass R1,
  // accumulated lazily from the union path's increments, so an angle costs at most one pass
  // over its widest path and none when every width collides.
  int64_t count = 0, sum_x = 0, sum_y = 0;
  int64_t outer_count = 0, outer_x = 0, outer_y = 0;  // the same against the outer target
  int accumulated = -1;  // union increments 0..accumulated are in the sums
  for (int j = all_reach_at; j < kNumWidths; ++j) {
    const int a = i * kNumWidths + j;
    bool collides = false;
    const Range m = mask_[size_t(a)];
    for (uint32_t c = m.begin; c < m.end && !collides; ++c) {
      const Chunk& ch = chunks_[c];
      const int row = v + ch.dy, x = u + ch.dx;
      if (row < ab[1] || row > ab[3] || x > ab[2] || x + 55 < ab[0]) continue;  // no object there
      collides = (ch.bits & all_objects.fetch(x, row)) != 0;
    }
    if (collides) continue;
    for (; accumulated < j; ++accumulated) {
      const Range r = union_delta_[size_t(i * kNumWidths + accumulated + 1)];
      const auto [c0, c1] = rows_within(chunks_, r.begin, r.end, v, tb[1], tb[3]);
      for (uint32_t c = c0; c < c1; ++c) {
        const Chunk& ch = chunks_[c];
        if (u + ch.dx > tb[2] || u + ch.dx + 55 < tb[0]) continue;
        uint64_t hit = ch.bits & target_plane.fetch(u + ch.dx, v + ch.dy);
        if (!hit) continue;
        int n = std::popcount(hit);
        count += n;
        sum_x += int64_t(ch.dx) * n + bit_position_sum(hit);
        sum_y += int64_t(ch.dy) * n;
      }
      if (!outer.plane) continue;
      const auto& ob = outer.box;
      const auto [o0, o1] = rows_within(chunks_, r.begin, r.end, v, ob[1], ob[3]);
      for (uint32_t c = o0; c < o1; ++c) {
        const Chunk& ch = chunks_[c];
        if (u + ch.dx > ob[2] || u + ch.dx + 55 < ob[0]) continue;
        uint64_t hit = ch.bits & outer.plane->fetch(u + ch.dx, v + ch.dy);
        if (!hit) continue;
        int n = std::popcount(hit);
        outer_count += n;
        outer_x += int64_t(ch.dx) * n + bit_position_sum(hit);
        outer_y += int64_t(ch.dy) * n;
      }
    }
    if (count == 0) continue;
    double cx = double(sum_x) / double(count), cy = double(sum_y) / double(count);
    if (cx * cx + cy * cy > tolerance_px2) continue;
    if (outer.plane) {
      if (outer_count == 0) continue;
      const double ox = double(outer_x) / double(outer_count),
                   oy = double(outer_y) / double(outer_count);
      if (ox * ox + oy * oy > tolerance_px2) continue;
    }
    out.set(i, j);
  }
}

void RuleAtlas::evaluate_batch(const ObjectPlanes& objects, const GraspPoint* points, size_t n,
                               ActionSet* out) const {
  evaluate_batch(objects, objects, points, n, out);
}

void RuleAtlas::evaluate_batch(const ObjectPlanes& collision, const ObjectPlanes& contact,
                               const GraspPoint* points, size_t n, ActionSet* out) const {
  evaluate_batch(collision, contact, points, n, out, kStabilityToleranceMm);
}

void RuleAtlas::evaluate_batch(const ObjectPlanes& collision, const ObjectPlanes& contact,
                               const GraspPoint* points, size_t n, ActionSet* out,
                               double stability_tolerance_mm,
                               const ObjectPlanes* contact_outer) const {
  if (!(stability_tolerance_mm > 0 && stability_tolerance_mm <= kStabilityToleranceMm))
    fail("RuleAtlas::evaluate: stability tolerance must be in (0, ", kStabilityToleranceMm,
         "] mm, got ", stability_tolerance_mm);
  const double tol_px = stability_tolerance_mm / 1000.0 / m_per_px_;
  const double tolerance_px2 = tol_px * tol_px;
  for (const ObjectPlanes* objects : {&collision, &contact})
    if (objects->pad() < radius_ + 1)
      fail("RuleAtlas::evaluate: object planes padded by ", objects->pad(), " px, need ",
           radius_ + 1);
  if (collision.rows() != contact.rows() || collision.cols() != contact.cols() ||
      collision.pad() != contact.pad())
    fail("RuleAtlas::evaluate: collision planes ", collision.cols(), " x ", collision.rows(),
         " (pad ", collision.pad(), ") and contact planes ", contact.cols(), " x ", contact.rows(),
         " (pad ", contact.pad(), ") differ");
  if (contact_outer &&
      (contact_outer->rows() != contact.rows() || contact_outer->cols() != contact.cols() ||
       contact_outer->pad() != contact.pad()))
    fail("RuleAtlas::evaluate: outer contact planes ", contact_outer->cols(), " x ",
         contact_outer->rows(), " (pad ", contact_outer->pad(), ") and contact planes ",
         contact.cols(), " x ", contact.rows(), " (pad ", contact.pad(), ") differ");
  struct State {
    int plane;
    std::array<int, 4> box;
    int last_failed;
    int outer_plane;
    std::array<int, 4> outer_box;
  };
  std::vector<State> state(n);
  for (size_t p = 0; p < n; ++p) {
    const int u = points[p].u, v = points[p].v;
    // Chunks reach `radius_` pixels around the point; their 8-byte fetches stay inside the
    // padded rows (ObjectPlanes keeps spare bytes at each row's end).
    if (u < radius_ - contact.pad() || v < radius_ - contact.pad() ||
        u >= contact.cols() + contact.pad() - radius_ ||
        v >= contact.rows() + contact.pad() - radius_)
      fail("RuleAtlas::evaluate: grasp point (", u, ", ", v, ") is outside the padded scene");
    const int plane = contact.plane_index(points[p].target);
    const uint16_t t = points[p].target;
    state[p] = {plane, plane > 0 ? contact.bbox(t) : std::array<int, 4>{}, 0, 0, {}};
    if (contact_outer && plane > 0) {
      state[p].outer_plane = contact_outer->plane_index(t);
      if (state[p].outer_plane > 0)
        state[p].outer_box = contact_outer->bbox(t);
      else
        state[p].plane = 0;  // no outer target: nothing can pass both
    }
    out[p] = ActionSet();
  }
  const ObjectPlanes::View all_objects = collision.view(0);
  const auto ab = collision.bbox(0);
  // Angle-major: one angle's chunks stay in cache while every point uses them.
  for (int i = 0; i < kNumAngles; ++i)
    for (size_t p = 0; p < n; ++p) {
      if (state[p].plane <= 0) continue;
      ObjectPlanes::View outer_view{};
      OuterTarget outer;
      if (contact_outer) {
        outer_view = contact_outer->view(state[p].outer_plane);
        outer = {&outer_view, state[p].outer_box};
      }
      evaluate_angle(i, points[p].u, points[p].v, contact.view(state[p].plane), all_objects,
                     state[p].box, ab, tolerance_px2, outer, state[p].last_failed, out[p]);
    }
}

ActionCheck RuleAtlas::explain(const ObjectPlanes& objects, int u, int v, int i, int j,
                               uint16_t target) const {
  if (i < 0 || i >= kNumAngles || j < 0 || j >= kNumWidths)
    fail("RuleAtlas::explain: action (", i, ", ", j, ") is outside 72 angles x 12 widths");
  if (objects.pad() < radius_ + 1)
    fail("RuleAtlas::explain: object planes padded by ", objects.pad(), " px, need ", radius_ + 1);
  if (u < radius_ - objects.pad() || v < radius_ - objects.pad() ||
      u >= objects.cols() + objects.pad() - radius_ ||
      v >= objects.rows() + objects.pad() - radius_)
    fail("RuleAtlas::explain: grasp point (", u, ", ", v, ") is outside the padded scene");
  ActionCheck out;
  const int plane = objects.plane_index(target);
  // R1: every mask pixel on any object, and which object holds most of them.
  const ObjectPlanes::View all = objects.view(0);
  std::vector<std::pair<uint16_t, int>> hits;
  const Range m = mask_[size_t(i * kNumWidths + j)];
  for (uint32_t c = m.begin; c < m.end; ++c) {
    const Chunk& ch = chunks_[c];
    uint64_t hit = ch.bits & all.fetch(u + ch.dx, v + ch.dy);
    out.collision_pixels += std::popcount(hit);
    for (; hit; hit &= hit - 1) {
      const int x = u + ch.dx + std::countr_zero(hit), y = v + ch.dy;
      const uint16_t label = objects.label_at(x, y);
      auto at =
          std::find_if(hits.begin(), hits.end(), [&](const auto& h) { return h.first == label; });
      if (at == hits.end())
        hits.push_back({label, 1});
      else
        ++at->second;
    }
  }
  const auto most = std::max_element(
      hits.begin(), hits.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
  if (most != hits.end()) out.collided = most->first;
  out.r1 = out.collision_pixels == 0;
  // R2 and R3 over the paths from the narrowest width up to j (the increments' union).
  out.contact_pixels.assign(size_t(fingers_), 0);
  int64_t count = 0, sum_x = 0, sum_y = 0;
  if (plane > 0) {
    const ObjectPlanes::View target_plane = objects.view(plane);
    for (int w = 0; w <= j; ++w) {
      for (int k = 0; k < fingers_; ++k) {
        const Range r = finger_delta_[size_t(i * kNumWidths + w) * fingers_ + k];
        for (uint32_t c = r.begin; c < r.end; ++c) {
          const Chunk& ch = chunks_[c];
          out.contact_pixels[size_t(k)] +=
              std::popcount(ch.bits & target_plane.fetch(u + ch.dx, v + ch.dy));
        }
      }
      const Range r = union_delta_[size_t(i * kNumWidths + w)];
      for (uint32_t c = r.begin; c < r.end; ++c) {
        const Chunk& ch = chunks_[c];
        const uint64_t hit = ch.bits & target_plane.fetch(u + ch.dx, v + ch.dy);
        const int n = std::popcount(hit);
        count += n;
        sum_x += int64_t(ch.dx) * n + bit_position_sum(hit);
        sum_y += int64_t(ch.dy) * n;
      }
    }
  }
  out.r2 = std::all_of(out.contact_pixels.begin(), out.contact_pixels.end(),
                       [](int n) { return n >= kMinContactPixels; });
  if (count > 0) {
    const double cx = double(sum_x) / double(count), cy = double(sum_y) / double(count);
    out.centre_offset_mm = std::sqrt(cx * cx + cy * cy) * m_per_px_ * 1000.0;
    out.r3 = cx * cx + cy * cy <= tolerance_px2_;
  }
  return out;
}

ActionSet RuleAtlas::evaluate(const ObjectPlanes& objects, int u, int v, uint16_t target) const {
  GraspPoint point{int16_t(u), int16_t(v), target};
  ActionSet out;
  evaluate_batch(objects, &point, 1, &out);
  return out;
}

}  // namespace xg
