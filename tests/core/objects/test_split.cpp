#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "core/common/error.h"
#include "core/objects/families.h"

namespace xg {

TEST(ObjectsSplit, HeldOutFamiliesAppearOnlyInTest) {
  const auto train = families(Split::Train), test = families(Split::Test);
  EXPECT_EQ(train.size(), 12u);
  EXPECT_EQ(test.size(), all_families().size());
  std::set<std::string> held_out;
  for (const auto& f : all_families())
    if (f.test_only) held_out.insert(f.name);
  EXPECT_EQ(held_out, (std::set<std::string>{"capsule", "ellipsoid", "hexagonal_prism", "t_shape",
                                             "wrench", "star"}));
  for (const auto& name : train) EXPECT_FALSE(held_out.count(name)) << name;
  // Both splits cover simple and complex families, and the held-out ones are 3 + 3.
  for (Split split : {Split::Train, Split::Test}) {
    int simple = 0, complex = 0;
    for (const auto& name : families(split))
      (family_info(name).complexity == Complexity::Simple ? simple : complex)++;
    EXPECT_GE(simple, 3) << split_name(split);
    EXPECT_GE(complex, 3) << split_name(split);
  }
  int held_simple = 0;
  for (const auto& name : held_out)
    held_simple += family_info(name).complexity == Complexity::Simple;
  EXPECT_EQ(held_simple, 3);
}

TEST(ObjectsSplit, SeedsAreDisjointAndSamplesDeterministic) {
  std::set<uint64_t> train_seeds, test_seeds;
  std::set<std::string> train_families, test_families;
  std::set<Complexity> train_kinds, test_kinds;
  std::set<std::pair<std::string, std::map<std::string, double>>> train_objects;
  const int n = 2000;
  for (uint64_t s = 0; s < n; ++s) {
    const ObjectSpec a = sample_object(Split::Train, s);
    EXPECT_EQ(a.seed, split_seed(Split::Train, s));
    train_seeds.insert(a.seed);
    train_families.insert(a.family);
    train_kinds.insert(a.complexity);
    train_objects.insert({a.family, a.dims});
    const ObjectSpec b = sample_object(Split::Test, s);
    test_seeds.insert(b.seed);
    test_families.insert(b.family);
    test_kinds.insert(b.complexity);
    // A spec reproduces from its family and seed alone.
    EXPECT_EQ(random_spec(b.family, b.seed).dims, b.dims);
  }
  EXPECT_EQ(train_seeds.size(), static_cast<size_t>(n));
  for (uint64_t s : test_seeds) EXPECT_FALSE(train_seeds.count(s));
  for (uint64_t s = 0; s < n; ++s) {
    const ObjectSpec b = sample_object(Split::Test, s);
    EXPECT_FALSE(train_objects.count({b.family, b.dims})) << b.family << " seed " << s;
  }
  // Every family of each split shows up, and train never draws a held-out family.
  const auto tr = families(Split::Train), te = families(Split::Test);
  EXPECT_EQ(train_families, std::set<std::string>(tr.begin(), tr.end()));
  EXPECT_EQ(test_families, std::set<std::string>(te.begin(), te.end()));
  EXPECT_EQ(train_kinds.size(), 2u);
  EXPECT_EQ(test_kinds.size(), 2u);
  // Deterministic.
  EXPECT_EQ(sample_object(Split::Test, 12345).dims, sample_object(Split::Test, 12345).dims);
  EXPECT_EQ(sample_object(Split::Test, 12345).family, sample_object(Split::Test, 12345).family);
}

TEST(ObjectsSplit, SplitSeedParityHoldsForExtremeSeeds) {
  for (uint64_t s : {0ULL, 1ULL, (1ULL << 63) - 1, 1ULL << 63, ~0ULL}) {
    EXPECT_NE(split_seed(Split::Train, s), split_seed(Split::Test, s));
    for (uint64_t t : {0ULL, 1ULL, (1ULL << 63) - 1, 1ULL << 63, ~0ULL})
      EXPECT_NE(split_seed(Split::Train, s), split_seed(Split::Test, t));
  }
}

TEST(ObjectsSplit, SplitNamesParse) {
  EXPECT_EQ(parse_split("train"), Split::Train);
  EXPECT_EQ(parse_split(split_name(Split::Test)), Split::Test);
  try {
    parse_split("val");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("parse_split: unknown split 'val'"), std::string::npos);
  }
}

}  // namespace xg
