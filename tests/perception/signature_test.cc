// Object signatures: the key format, stability under noise, the bucket-edge candidate rule
// (randomized with a fixed, overridable seed), and separation of different objects.

#include "fg/perception/signature.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <random>

#include "fg/models/error.h"

namespace fg::perception {
namespace {

// Seed and count of the randomized tests; FG_SEED and FG_COUNT override them for soak runs.
std::uint32_t Seed() { return std::getenv("FG_SEED") ? std::atoi(std::getenv("FG_SEED")) : 12345; }
int Count() { return std::getenv("FG_COUNT") ? std::atoi(std::getenv("FG_COUNT")) : 2000; }

ObjectEstimate Estimate(PrimitiveType type, const Eigen::Vector3d& size) {
  ObjectEstimate e;
  e.primitive.type = type;
  e.primitive.size_m = size;
  e.dims_m = size;
  return e;
}

bool Contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

TEST(SignatureTest, KeyFormat) {
  EXPECT_EQ(ComputeSignature(PrimitiveType::kBox, Eigen::Vector3d(0.1, 0.06, 0.16)).key,
            "box:60x100x160@10mm");  // box edges sorted: the face it stands on does not matter
  EXPECT_EQ(ComputeSignature(PrimitiveType::kBox, Eigen::Vector3d(0.16, 0.1, 0.06)).key,
            "box:60x100x160@10mm");
  EXPECT_EQ(ComputeSignature(PrimitiveType::kCylinder, Eigen::Vector3d(0.07, 0.07, 0.2)).key,
            "cylinder:d70xh200@10mm");
  EXPECT_EQ(ComputeSignature(PrimitiveType::kSphere, Eigen::Vector3d::Constant(0.081)).key,
            "sphere:d80@10mm");
  SignatureOptions coarse;
  coarse.bucket_m = 0.025;
  coarse.edge_margin_m = 0.005;
  const ObjectSignature s =
      ComputeSignature(PrimitiveType::kBox, Eigen::Vector3d(0.1, 0.06, 0.16), coarse);
  EXPECT_EQ(s.key, "box:50x100x150@25mm");
  EXPECT_EQ(s.buckets, (std::vector<int>{2, 4, 6}));
  // The hash is of the key.
  EXPECT_EQ(s.hash,
            ComputeSignature(PrimitiveType::kBox, Eigen::Vector3d(0.06, 0.16, 0.1), coarse).hash);
  EXPECT_NE(s.hash, ComputeSignature(PrimitiveType::kBox, Eigen::Vector3d(0.1, 0.06, 0.16)).hash);
}

TEST(SignatureTest, NoisyViewsInsideABucketShareTheKey) {
  std::mt19937 rng(Seed());
  std::normal_distribution<double> noise(0.0, 0.0012);  // mm-level estimation error
  const Eigen::Vector3d truth(0.06, 0.10, 0.16);        // mid-bucket at 10 mm
  const std::string key = ComputeSignature(PrimitiveType::kBox, truth).key;
  int same = 0;
  for (int i = 0; i < Count(); ++i) {
    const Eigen::Vector3d view = truth + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    same += ComputeSignature(PrimitiveType::kBox, view).key == key ? 1 : 0;
  }
  // |error| < 5 mm in all three (4 σ): essentially always.
  EXPECT_GE(same, Count() - 1);
}

// The guarantee of rule 3: two estimates within edge_margin_m in every dimension match
// (the key of each is a candidate of the other), wherever the buckets' edges fall.
TEST(SignatureTest, EstimatesWithinTheMarginAlwaysMatch) {
  std::mt19937 rng(Seed() + 1);
  std::uniform_real_distribution<double> size(0.03, 0.4);
  const SignatureOptions options;
  std::uniform_real_distribution<double> delta(-options.edge_margin_m * 0.999,
                                               options.edge_margin_m * 0.999);
  int across_an_edge = 0;
  for (int i = 0; i < Count(); ++i) {
    for (PrimitiveType type :
         {PrimitiveType::kBox, PrimitiveType::kCylinder, PrimitiveType::kSphere}) {
      Eigen::Vector3d a(size(rng), size(rng), size(rng));
      if (type == PrimitiveType::kCylinder) a.y() = a.x();
      if (type == PrimitiveType::kSphere) a.setConstant(a.x());
      Eigen::Vector3d b = a + Eigen::Vector3d(delta(rng), delta(rng), delta(rng));
      if (type == PrimitiveType::kCylinder) b.y() = b.x();
      if (type == PrimitiveType::kSphere) b.setConstant(b.x());
      if (type == PrimitiveType::kBox) {
        // Keep the sorted order the same, so each dimension is compared with its own.
        std::array<double, 3> sa = {a.x(), a.y(), a.z()}, sb = {b.x(), b.y(), b.z()};
        std::sort(sa.begin(), sa.end());
        std::sort(sb.begin(), sb.end());
        a = Eigen::Vector3d(sa[0], sa[1], sa[2]);
        b = Eigen::Vector3d(sb[0], sb[1], sb[2]);
      }
      const std::string ka = ComputeSignature(type, a).key, kb = ComputeSignature(type, b).key;
      across_an_edge += ka != kb ? 1 : 0;
      ASSERT_TRUE(Contains(CandidateSignatures(type, a), kb))
          << ka << " vs " << kb << " (" << a.transpose() << " / " << b.transpose() << ")";
      ASSERT_TRUE(SignaturesMatch(Estimate(type, a), Estimate(type, b)));
    }
  }
  // The test exercised the edges: plenty of pairs fell into different buckets.
  EXPECT_GT(across_an_edge, Count() / 4);
}

TEST(SignatureTest, CandidatesOnlyNearEdges) {
  // 65.0 mm is on the edge between the 60 and 70 buckets, 61 mm is well inside 60.
  const auto near_edge =
      CandidateSignatures(PrimitiveType::kSphere, Eigen::Vector3d::Constant(0.0649));
  EXPECT_EQ(near_edge, (std::vector<std::string>{"sphere:d60@10mm", "sphere:d70@10mm"}));
  EXPECT_EQ(CandidateSignatures(PrimitiveType::kSphere, Eigen::Vector3d::Constant(0.061)),
            (std::vector<std::string>{"sphere:d60@10mm"}));
  // Three dimensions at edges: 2³ candidates, the key first.
  const auto eight =
      CandidateSignatures(PrimitiveType::kBox, Eigen::Vector3d(0.0651, 0.1049, 0.1551));
  EXPECT_EQ(eight.size(), 8u);
  EXPECT_EQ(eight.front(),
            ComputeSignature(PrimitiveType::kBox, Eigen::Vector3d(0.0651, 0.1049, 0.1551)).key);
}

TEST(SignatureTest, DifferentObjectsDiffer) {
  const ObjectEstimate box = Estimate(PrimitiveType::kBox, Eigen::Vector3d(0.10, 0.06, 0.16));
  const ObjectEstimate bigger_box =
      Estimate(PrimitiveType::kBox, Eigen::Vector3d(0.10, 0.075, 0.16));
  const ObjectEstimate cylinder =
      Estimate(PrimitiveType::kCylinder, Eigen::Vector3d(0.07, 0.07, 0.2));
  const ObjectEstimate mug = Estimate(PrimitiveType::kCylinder, Eigen::Vector3d(0.08, 0.08, 0.1));
  const ObjectEstimate ball = Estimate(PrimitiveType::kSphere, Eigen::Vector3d::Constant(0.07));
  const std::vector<const ObjectEstimate*> all = {&box, &bigger_box, &cylinder, &mug, &ball};
  for (size_t i = 0; i < all.size(); ++i) {
    for (size_t j = i + 1; j < all.size(); ++j) {
      EXPECT_FALSE(SignaturesMatch(*all[i], *all[j]))
          << ComputeSignature(*all[i]).key << " vs " << ComputeSignature(*all[j]).key;
    }
  }
  // Same size, another type: never the same key.
  EXPECT_NE(ComputeSignature(PrimitiveType::kBox, Eigen::Vector3d(0.07, 0.07, 0.07)).key,
            ComputeSignature(PrimitiveType::kSphere, Eigen::Vector3d(0.07, 0.07, 0.07)).key);
}

TEST(SignatureTest, BadInput) {
  EXPECT_THROW(ComputeSignature(PrimitiveType::kBox, Eigen::Vector3d(0.1, 0.0, 0.1)), InputError);
  EXPECT_THROW(ComputeSignature(PrimitiveType::kBox, Eigen::Vector3d(0.1, std::nan(""), 0.1)),
               InputError);
  SignatureOptions bad;
  bad.edge_margin_m = 0.006;  // ≥ bucket / 2
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("edge_margin_m"), std::string::npos);
  EXPECT_THROW(ComputeSignature(PrimitiveType::kBox, Eigen::Vector3d::Constant(0.1), bad),
               InputError);
}

// Rule 5: an estimate whose primitive was a close choice lists its own candidates first and
// then the other primitive's; its key stays its own; without the alternative a box and a
// cylinder of the same footprint never match.
TEST(SignatureTest, ACloseChoiceListsTheOtherPrimitive) {
  ObjectEstimate box_view;
  box_view.primitive.type = PrimitiveType::kBox;
  box_view.primitive.size_m = Eigen::Vector3d(0.12, 0.09, 0.25);
  ObjectEstimate cylinder_view;
  cylinder_view.primitive.type = PrimitiveType::kCylinder;
  cylinder_view.primitive.size_m = Eigen::Vector3d(0.101, 0.101, 0.251);
  EXPECT_FALSE(SignaturesMatch(box_view, cylinder_view));
  box_view.alternative = cylinder_view.primitive;
  const std::vector<std::string> keys = CandidateSignatures(box_view);
  ASSERT_GE(keys.size(), 2u);
  EXPECT_EQ(keys.front(), ComputeSignature(box_view).key);
  EXPECT_EQ(ComputeSignature(box_view).key, "box:90x120x250@10mm");
  EXPECT_TRUE(Contains(keys, "cylinder:d100xh250@10mm"));
  EXPECT_TRUE(SignaturesMatch(box_view, cylinder_view));
  EXPECT_TRUE(SignaturesMatch(cylinder_view, box_view));
  const std::vector<ObjectSignature> set = CandidateSignatureSet(box_view);
  EXPECT_EQ(set.front().type, PrimitiveType::kBox);
  EXPECT_EQ(set.back().type, PrimitiveType::kCylinder);
}

}  // namespace
}  // namespace fg::perception
