#pragma once
// Procedural object families with randomised, graspable dimensions, and the train/test split.
//
// Families (S = simple, a single convex primitive; C = complex, a union of convex parts):
//   S box, cylinder, sphere, capsule, ellipsoid, triangular_prism, hexagonal_prism
//   C mug (hollow cup + handle), l_shape, t_shape, u_shape, hammer, wrench, spatula, ring,
//     cross, star, bottle
// Every object fits in a box with each side in [kMinThickness_m, kMaxObjectSize_m] and its
// longest side at least kMinObjectSize_m. Flat families (the letter shapes, hammer, wrench,
// spatula, ring, cross, star) lie flat; mug, bottle, cylinder and the prisms stand upright;
// capsule and ellipsoid lie on their long side.
//
// Split rule (documented contract, tested):
//   * Held-out families, test only: capsule, ellipsoid, hexagonal_prism (simple) and t_shape,
//     wrench, star (complex). families(Train) is the other 12; families(Test) is all 18.
//   * Held-out seeds: sample_object(split, seed) draws from generator seed
//     mix64(2 * seed + (split == Test)), so the train stream uses even pre-images and the test
//     stream odd ones; mix64 is a bijection, so no train object ever shares a generator seed
//     with a test object, whatever seeds the caller passes (0, 1, 2 ... in both splits).
//   Hence train and test objects are disjoint: a test object is either of a held-out family or
//   of a shared family with dimensions drawn from a seed the train split never uses.
#include <cstdint>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "core/objects/object.h"

namespace xg {

inline constexpr double kMinObjectSize_m = 0.015;  // longest side at least 15 mm
inline constexpr double kMaxObjectSize_m = 0.200;  // every side at most 200 mm
inline constexpr double kMinThickness_m = 0.003;   // every side at least 3 mm

enum class Split { Train, Test };

// "train" / "test"; parse_split throws xg::Error naming the value otherwise.
std::string split_name(Split split);
Split parse_split(const std::string& name);

struct FamilyInfo {
  std::string name;
  Complexity complexity;
  bool test_only;  // held out of the training split
};

// Every family, in a fixed order (the order of the list above).
const std::vector<FamilyInfo>& all_families();
// The info of one family; throws xg::Error naming an unknown family.
const FamilyInfo& family_info(const std::string& family);
// The families a split draws from, in all_families() order.
std::vector<std::string> families(Split split);

// A fully determined object: family and named dimensions (metres, radians or fractions, as
// each name says). make_object needs nothing else, so a spec can be stored or edited.
struct ObjectSpec {
  std::string family;
  Complexity complexity = Complexity::Simple;
  uint64_t seed = 0;                   // generator seed the dimensions were drawn from
  std::map<std::string, double> dims;  // e.g. {"radius_m", 0.03}, {"height_m", 0.1}
};

// Draws the dimensions of `family` from std::mt19937_64 seeded with
// mix64(seed ^ fnv1a64(family)) (deterministic on every platform; see random.h). Throws
// xg::Error naming an unknown family.
ObjectSpec random_spec(const std::string& family, uint64_t seed);

// Picks a family uniformly from families(split) (first draw of std::mt19937_64 seeded with
// s = split_seed(split, seed)) and returns random_spec(family, s), so spec.seed == s and the spec
// can be regenerated from (family, spec.seed) alone. Deterministic for (split, seed).
ObjectSpec sample_object(Split split, uint64_t seed);
// mix64(2 * seed + (split == Test)).
uint64_t split_seed(Split split, uint64_t seed);

// Builds the object a spec describes: parts in the object frame (z up, natural base at z = 0,
// com at x = y = 0), volume and centre of mass. Throws xg::Error naming the family and the
// dimension when one is missing, not finite or out of its valid range.
Object make_object(const ObjectSpec& spec);
// make_object(random_spec(family, seed)).
Object make_object(const std::string& family, uint64_t seed);

}  // namespace xg
