#pragma once
// The Graspability Decision Rule (docs/design.md "Decision rule"), evaluated for all 864 actions at
// a grasp point:
//   R1  the mask M(a) does not overlap any object (collision);
//   R2  every finger's own path reaches the target object (contact; one finger alone fails);
//   R3  the centre of (P(a) ∩ target) lies within kStabilityToleranceMm of the grasp point.
// And the quality q of the feasible set S: q = 1 if |S| = 1, else 1 - (rank(j) - 1)/(|S| - 1),
// rank over the distinct width indices in S, ascending (equal widths share a rank).
//
// Speed: a RuleAtlas is the atlas compiled into 56-pixel row chunks relative to the grasp
// point: masks per action, and per angle the path *increments* from width j-1 to j, per finger
// and for the union. R2 and R3 then accumulate over j in one pass per angle; R1 runs only for
// actions that pass them; an angle whose widest path misses the target's bounding box is skipped.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/common/bitmap.h"
#include "core/gripper/atlas.h"

namespace xg {

inline constexpr double kStabilityToleranceMm = 6.0;  // R3: |centre(P ∩ object)| bound
inline constexpr int kMinContactPixels = 1;           // R2: pixels of each finger's path on it

struct GraspPoint {
  int16_t u = 0, v = 0;  // scene pixel
  uint16_t target = 0;   // object label the rule's R2/R3 use
};

// Feasibility of the 864 actions, bit i * 12 + j.
struct ActionSet {
  std::array<uint64_t, 14> bits{};
  bool test(int i, int j) const {
    int a = i * kNumWidths + j;
    return (bits[size_t(a >> 6)] >> (a & 63)) & 1ULL;
  }
  void set(int i, int j) {
    int a = i * kNumWidths + j;
    bits[size_t(a >> 6)] |= 1ULL << (a & 63);
  }
  int count() const;
  bool any() const;
};

// Quality of action (i, j) given the feasible set (0 when (i, j) is infeasible).
double action_quality(const ActionSet& feasible, int i, int j);
// All 864 qualities, index i * 12 + j.
std::vector<float> action_qualities(const ActionSet& feasible);

// Objects of a scene as padded bit planes for chunk fetches at any offset.
class ObjectPlanes {
 public:
  // `labels`: rows x cols label values, row-major (0 = free); `pad` pixels of free border are
  // added around it (use RuleAtlas::radius() + 1 or more). One plane for all objects and one
  // per label present.
  ObjectPlanes(const uint16_t* labels, int rows, int cols, int pad);
  int rows() const { return rows_; }
  int cols() const { return cols_; }
  int pad() const { return pad_; }
  uint16_t label_at(int u, int v) const;
  // 56 bits starting at pixel (u, v) (bit b = pixel u + b) of plane `plane` (0 = all objects,
  // plane_index(label) for one label). Pixels within `pad` beyond the image read as free.
  uint64_t fetch(int plane, int u, int v) const { return view(plane).fetch(u, v); }
  // A plane's raw view for tight loops: fetch(u, v) as above without the plane lookup.
  struct View {
    const uint8_t* origin;  // pixel (0, 0) row start, pad applied
    int stride;
    int pad;
    uint64_t fetch(int u, int v) const {
      const uint8_t* row = origin + ptrdiff_t(v) * stride;
      int x = u + pad;
      uint64_t w;
      __builtin_memcpy(&w, row + (x >> 3), 8);
      return (w >> (x & 7)) & ((1ULL << 56) - 1);
    }
  };
  View view(int plane) const {
    return {planes_[size_t(plane)].data() + size_t(pad_) * size_t(stride_), stride_, pad_};
  }
  // Plane of `label`, or -1 when the label is absent.
  int plane_index(uint16_t label) const;
  // Bounding box (u0, v0, u1, v1 inclusive) of a label (0 = all objects); all -1 when absent.
  std::array<int, 4> bbox(uint16_t label) const;
  // Labels present, ascending.
  const std::vector<uint16_t>& labels() const { return present_; }

 private:
  int rows_, cols_, pad_, stride_;
  std::vector<uint16_t> labels_;
  std::vector<std::vector<uint8_t>> planes_;  // [0] = all objects, then one per present label
  std::vector<uint16_t> present_;
  std::vector<std::array<int, 4>> bboxes_;  // per plane
};

// Why one action passes or fails the rule at one point (RuleAtlas::explain): each of R1-R3 on its
// own, judged in full (no early exit), so a failing grasp can name the rule it breaks.
struct ActionCheck {
  bool r1 = false;                  // the fingertip mask touches no object
  int collision_pixels = 0;         // mask pixels on an object
  uint16_t collided = 0;            // the label most of them lie on (0: none)
  bool r2 = false;                  // every finger's own path reaches the target
  std::vector<int> contact_pixels;  // per finger: its path's pixels on the target
  bool r3 = false;                  // the centre of (path ∩ target) within kStabilityToleranceMm
  double centre_offset_mm = -1;     // |centre(path ∩ target)|; -1 when the path misses the target
  bool passes() const { return r1 && r2 && r3; }
};

class RuleAtlas {
 public:
  explicit RuleAtlas(const Atlas& atlas);
  int finger_count() const { return fingers_; }
  int radius() const { return radius_; }  // max |offset| of any chunk pixel
  double m_per_px() const { return m_per_px_; }

  // All 864 actions at grasp point (u, v) against the scene's objects; R1 against all of them,
  // R2 and R3 against `target` (a label present in `objects`). Throws when the padding of
  // `objects` is smaller than radius() + 1.
  ActionSet evaluate(const ObjectPlanes& objects, int u, int v, uint16_t target) const;
  // evaluate() for n points at once (angle-major, so each angle's chunks are read from cache
  // for all points): out[k] belongs to points[k]; a point whose target is absent gets none.
  void evaluate_batch(const ObjectPlanes& objects, const GraspPoint* points, size_t n,
                      ActionSet* out) const;
  // The same with R1 judged against the objects of `collision` and R2/R3 against the targets in
  // `contact` (e.g. the objects grown for a clearance, and shrunk to what is surely object); both
  // of the same size and padding. A point whose target `contact` lacks gets none.
  void evaluate_batch(const ObjectPlanes& collision, const ObjectPlanes& contact,
                      const GraspPoint* points, size_t n, ActionSet* out) const;
  // ...and with R3's tolerance `stability_tolerance_mm` instead of kStabilityToleranceMm (a
  // search's margin: grasps whose contact centre stays well inside the tolerance), and, when
  // `contact_outer` is given, R3 against its targets too (both must hold). `contact_outer` must
  // hold every target pixel of `contact` (the targets grown, where `contact` has them shrunk):
  // R2 on it then follows from R2 on `contact`. Same size and padding as the others.
  void evaluate_batch(const ObjectPlanes& collision, const ObjectPlanes& contact,
                      const GraspPoint* points, size_t n, ActionSet* out,
                      double stability_tolerance_mm,
                      const ObjectPlanes* contact_outer = nullptr) const;

  // Action (i, j) at (u, v) against the objects (R1) and `target` (R2, R3), each part of the rule
  // separately; passes() agrees with evaluate(). Throws as evaluate() does, and for i, j out of
  // range.
  ActionCheck explain(const ObjectPlanes& objects, int u, int v, int i, int j,
                      uint16_t target) const;

  struct Chunk {
    int16_t dy, dx;
    uint64_t bits;  // 56 pixels from dx
  };

 private:
  struct Range {
    uint32_t begin = 0, end = 0;
  };
  // The second target (outer plane and its box) for R3 only; outer_plane null: none.
  struct OuterTarget {
    const ObjectPlanes::View* plane = nullptr;
    std::array<int, 4> box{};
  };
  void evaluate_angle(int i, int u, int v, const ObjectPlanes::View& target_plane,
                      const ObjectPlanes::View& all_objects, const std::array<int, 4>& tb,
                      const std::array<int, 4>& ab, double tolerance_px2, const OuterTarget& outer,
                      int& last_failed, ActionSet& out) const;
  int fingers_ = 0;
  int radius_ = 0;
  double m_per_px_ = 0;
  double tolerance_px2_ = 0;
  std::vector<Chunk> chunks_;
  std::vector<Range> mask_;                          // [i * 12 + j]
  std::vector<Range> union_delta_;                   // [i * 12 + j]
  std::vector<Range> finger_delta_;                  // [(i * 12 + j) * fingers + k]
  std::vector<std::array<int16_t, 4>> angle_bbox_;   // widest path per angle: dx0, dy0, dx1, dy1
  std::vector<std::array<int16_t, 4>> finger_bbox_;  // widest path per (angle, finger)
};

}  // namespace xg
