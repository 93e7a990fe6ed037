// Hierarchical clustering (paper §II-B): hand-computed hierarchies for each linkage, agreement
// with a brute-force agglomeration, separated blobs with outliers, a basket-handle U shape, and
// the running time at task-map sizes.

#include "fg/planning/clustering.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <random>
#include <vector>

#include "fg/models/error.h"

namespace fg::planning {
namespace {

/// Seed of the randomized tests, overridable for soak runs (FG_TEST_SEED).
unsigned TestSeed() {
  const char* s = std::getenv("FG_TEST_SEED");
  return s ? static_cast<unsigned>(std::strtoul(s, nullptr, 10)) : 20081201u;
}

using Partition = std::vector<std::vector<int>>;

// Clusters as sorted member lists, sorted; outliers left out.
Partition ToPartition(const std::vector<int>& labels) {
  int num = 0;
  for (const int l : labels) num = std::max(num, l + 1);
  Partition p(num);
  for (size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] >= 0) p[labels[i]].push_back(static_cast<int>(i));
  }
  std::sort(p.begin(), p.end());
  return p;
}

ClusteringOptions Options(Linkage linkage, double cut, int min_size = 1) {
  ClusteringOptions o;
  o.linkage = linkage;
  o.cut_distance = cut;
  o.min_cluster_size = min_size;
  return o;
}

TEST(ClusteringTest, OptionsAreValidated) {
  std::string why;
  EXPECT_TRUE(ClusteringOptions().IsValid(&why)) << why;
  ClusteringOptions o;
  o.cut_distance = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("cut_distance"), std::string::npos);
  o = ClusteringOptions();
  o.min_cluster_size = 0;
  EXPECT_FALSE(o.IsValid(&why));
  o = ClusteringOptions();
  o.weights = Eigen::Vector3d(1.0, -1.0, 1.0);
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("weights[1]"), std::string::npos) << why;

  const Eigen::MatrixXd points = Eigen::MatrixXd::Zero(3, 4);
  o = ClusteringOptions();
  o.weights = Eigen::Vector2d(1.0, 1.0);  // 2 weights for 3-D points
  EXPECT_THROW(ClusterPoints(points, o), InputError);
  Eigen::MatrixXd bad = points;
  bad(1, 2) = std::nan("");
  EXPECT_THROW(ClusterPoints(bad, ClusteringOptions()), InputError);
  o = ClusteringOptions();
  o.cut_distance = -1.0;
  EXPECT_THROW(ClusterPoints(points, o), InputError);
}

// Points 0, 1, 3, 7 on a line. Pairwise: d01 = 1, d02 = 3, d03 = 7, d12 = 2, d13 = 6, d23 = 4.
// Every linkage first merges {0, 1} at 1 (node 4). Then
//   single:   d({0,1}, 2) = min(3, 2) = 2,  d({0,1}, 3) = 6, d(2, 3) = 4 → {0,1,2} at 2;
//             d({0,1,2}, 3) = min(7, 6, 4) = 4.
//   complete: d({0,1}, 2) = max(3, 2) = 3,  d({0,1}, 3) = 7, d(2, 3) = 4 → {0,1,2} at 3;
//             d({0,1,2}, 3) = max(7, 6, 4) = 7.
//   average:  d({0,1}, 2) = (3 + 2)/2 = 2.5, d({0,1}, 3) = 6.5, d(2, 3) = 4 → {0,1,2} at 2.5;
//             d({0,1,2}, 3) = (7 + 6 + 4)/3 = 17/3.
TEST(ClusteringTest, TinyExampleByHandForEachLinkage) {
  Eigen::MatrixXd points(1, 4);
  points << 0.0, 1.0, 3.0, 7.0;
  struct Case {
    Linkage linkage;
    double h2, h3;
  };
  for (const Case& c : {Case{Linkage::kSingle, 2.0, 4.0}, Case{Linkage::kComplete, 3.0, 7.0},
                        Case{Linkage::kAverage, 2.5, 17.0 / 3.0}}) {
    SCOPED_TRACE(ToString(c.linkage));
    const ClusteringResult r = ClusterPoints(points, Options(c.linkage, 100.0));
    ASSERT_EQ(r.dendrogram.size(), 3u);
    EXPECT_EQ(r.dendrogram[0].a, 0);
    EXPECT_EQ(r.dendrogram[0].b, 1);
    EXPECT_DOUBLE_EQ(r.dendrogram[0].distance, 1.0);
    EXPECT_EQ(r.dendrogram[0].size, 2);
    EXPECT_EQ(r.dendrogram[1].a, 2);
    EXPECT_EQ(r.dendrogram[1].b, 4);
    EXPECT_NEAR(r.dendrogram[1].distance, c.h2, 1e-12);
    EXPECT_EQ(r.dendrogram[1].size, 3);
    EXPECT_EQ(r.dendrogram[2].a, 3);
    EXPECT_EQ(r.dendrogram[2].b, 5);
    EXPECT_NEAR(r.dendrogram[2].distance, c.h3, 1e-12);
    EXPECT_EQ(r.dendrogram[2].size, 4);
    ASSERT_EQ(r.num_clusters(), 1);  // cut above everything
    EXPECT_NEAR(r.means[0][0], 11.0 / 4.0, 1e-12);
  }
  // Cuts between the heights separate the linkages.
  const std::vector<int> three_one = {0, 0, 0, 1};
  const std::vector<int> two_one_one = {0, 0, 1, 2};  // ties in size: lower index first
  EXPECT_EQ(ClusterPoints(points, Options(Linkage::kSingle, 2.2)).labels, three_one);
  EXPECT_EQ(ClusterPoints(points, Options(Linkage::kAverage, 2.2)).labels, two_one_one);
  EXPECT_EQ(ClusterPoints(points, Options(Linkage::kComplete, 2.2)).labels, two_one_one);
  EXPECT_EQ(ClusterPoints(points, Options(Linkage::kAverage, 2.7)).labels, three_one);
  EXPECT_EQ(ClusterPoints(points, Options(Linkage::kComplete, 2.7)).labels, two_one_one);
  EXPECT_EQ(ClusterPoints(points, Options(Linkage::kSingle, 5.0)).num_clusters(), 1);
  EXPECT_EQ(ClusterPoints(points, Options(Linkage::kAverage, 5.0)).labels, three_one);
  EXPECT_EQ(ClusterPoints(points, Options(Linkage::kAverage, 6.0)).num_clusters(), 1);
  EXPECT_EQ(ClusterPoints(points, Options(Linkage::kComplete, 6.0)).labels, three_one);

  // Minimum size: at cut 2.2 complete linkage keeps {0, 1}; 2 and 3 are outliers.
  const ClusteringResult r = ClusterPoints(points, Options(Linkage::kComplete, 2.2, 2));
  EXPECT_EQ(r.labels, (std::vector<int>{0, 0, -1, -1}));
  EXPECT_EQ(r.num_clusters(), 1);
  EXPECT_EQ(r.sizes, std::vector<int>{2});
  EXPECT_EQ(r.num_outliers, 2);
  EXPECT_EQ(r.num_dropped_clusters, 2);
  EXPECT_NEAR(r.means[0][0], 0.5, 1e-12);
}

// (0,0) (0,1) (10,0) (10,1): plain Euclidean pairs them by x; with the x weight 0 only y counts.
TEST(ClusteringTest, WeightsScaleTheMetric) {
  Eigen::MatrixXd points(2, 4);
  points << 0, 0, 10, 10, 0, 1, 0, 1;
  const ClusteringResult plain = ClusterPoints(points, Options(Linkage::kSingle, 2.0));
  EXPECT_EQ(ToPartition(plain.labels), (Partition{{0, 1}, {2, 3}}));
  ClusteringOptions o = Options(Linkage::kSingle, 0.5);
  o.weights = Eigen::Vector2d(0.0, 1.0);
  EXPECT_EQ(ToPartition(ClusterPoints(points, o).labels), (Partition{{0, 2}, {1, 3}}));
  // w = 4 on y doubles y distances: (0,0)–(0,1) becomes 2, so a cut of 1.5 splits all four.
  o = Options(Linkage::kComplete, 1.5);
  o.weights = Eigen::Vector2d(1.0, 4.0);
  EXPECT_EQ(ClusterPoints(points, o).num_clusters(), 4);
  o.cut_distance = 2.0;
  EXPECT_EQ(ToPartition(ClusterPoints(points, o).labels), (Partition{{0, 1}, {2, 3}}));
}

// Reference: naive agglomeration, linkage distances recomputed from their definitions.
std::vector<double> BruteForceHeights(const Eigen::MatrixXd& X, Linkage linkage, double cut,
                                      Partition* flat) {
  const int n = static_cast<int>(X.cols());
  std::vector<std::vector<int>> clusters(n);
  for (int i = 0; i < n; ++i) clusters[i] = {i};
  std::vector<double> heights;
  flat->clear();
  while (clusters.size() > 1) {
    double best = std::numeric_limits<double>::infinity();
    size_t bi = 0, bj = 1;
    for (size_t i = 0; i < clusters.size(); ++i) {
      for (size_t j = i + 1; j < clusters.size(); ++j) {
        double agg = linkage == Linkage::kSingle ? std::numeric_limits<double>::infinity() : 0.0;
        for (const int p : clusters[i]) {
          for (const int q : clusters[j]) {
            const double d = (X.col(p) - X.col(q)).norm();
            if (linkage == Linkage::kSingle) agg = std::min(agg, d);
            if (linkage == Linkage::kComplete) agg = std::max(agg, d);
            if (linkage == Linkage::kAverage) agg += d;
          }
        }
        if (linkage == Linkage::kAverage) {
          agg /= static_cast<double>(clusters[i].size() * clusters[j].size());
        }
        if (linkage == Linkage::kWard) {
          // From its definition: √(2 n_i n_j / (n_i + n_j)) times the centroids' distance.
          Eigen::VectorXd ci = Eigen::VectorXd::Zero(X.rows());
          Eigen::VectorXd cj = Eigen::VectorXd::Zero(X.rows());
          for (const int p : clusters[i]) ci += X.col(p);
          for (const int q : clusters[j]) cj += X.col(q);
          const double ni = static_cast<double>(clusters[i].size());
          const double nj = static_cast<double>(clusters[j].size());
          agg = std::sqrt(2.0 * ni * nj / (ni + nj)) * (ci / ni - cj / nj).norm();
        }
        if (agg < best) {
          best = agg;
          bi = i;
          bj = j;
        }
      }
    }
    if (best > cut && flat->empty()) {
      *flat = clusters;
      for (auto& c : *flat) std::sort(c.begin(), c.end());
      std::sort(flat->begin(), flat->end());
    }
    heights.push_back(best);
    clusters[bi].insert(clusters[bi].end(), clusters[bj].begin(), clusters[bj].end());
    clusters.erase(clusters.begin() + static_cast<std::ptrdiff_t>(bj));
  }
  if (flat->empty()) *flat = {clusters[0]};
  for (auto& c : *flat) std::sort(c.begin(), c.end());
  std::sort(flat->begin(), flat->end());
  return heights;
}

TEST(ClusteringTest, AgreesWithBruteForceAgglomeration) {
  std::mt19937 rng(TestSeed());
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const int n = 45;
  Eigen::MatrixXd X(3, n);
  for (int i = 0; i < n; ++i) {
    for (int d = 0; d < 3; ++d) X(d, i) = uniform(rng);
  }
  for (const Linkage linkage :
       {Linkage::kSingle, Linkage::kAverage, Linkage::kComplete, Linkage::kWard}) {
    SCOPED_TRACE(ToString(linkage));
    Partition unused;
    const std::vector<double> heights = BruteForceHeights(X, linkage, 1e9, &unused);
    const ClusteringResult full = ClusterPoints(X, Options(linkage, 1e9));
    ASSERT_EQ(full.dendrogram.size(), heights.size());
    for (size_t t = 0; t < heights.size(); ++t) {
      EXPECT_NEAR(full.dendrogram[t].distance, heights[t], 1e-12) << "merge " << t;
      if (t > 0) {
        EXPECT_GE(full.dendrogram[t].distance, full.dendrogram[t - 1].distance);
      }
    }
    EXPECT_EQ(full.dendrogram.back().size, n);
    // Flat cuts halfway between consecutive heights, at a few levels of the hierarchy.
    for (const size_t level : {size_t{10}, size_t{25}, size_t{38}}) {
      const double cut = 0.5 * (heights[level] + heights[level + 1]);
      Partition expected;
      BruteForceHeights(X, linkage, cut, &expected);
      const ClusteringResult r = ClusterPoints(X, Options(linkage, cut));
      EXPECT_EQ(ToPartition(r.labels), expected) << "cut " << cut;
      EXPECT_EQ(r.num_clusters(), n - static_cast<int>(level) - 1);
    }
  }
}

// Blobs on a line at 0, 1, 2, 10 and 11 (8 points each, spread 0.01): under single linkage the
// significant merges are at 0.98 (three times) and 7.98, so the widest gap leaves two clusters, the
// three blobs near 0 and the two near 10. A lone point far away merges last, at ≈ 100, but
// is not significant (size 1 < min 5): it stays an outlier and does not set the cut.
TEST(ClusteringTest, LargestGapCutIgnoresOutliers) {
  std::vector<double> x;
  for (const double centre : {0.0, 1.0, 2.0, 10.0, 11.0}) {
    for (int i = 0; i < 8; ++i) x.push_back(centre + 0.01 * (i - 3.5) / 3.5);
  }
  x.push_back(110.0);
  const Eigen::MatrixXd X = Eigen::Map<const Eigen::MatrixXd>(x.data(), 1, static_cast<Eigen::Index>(x.size()));
  ClusteringOptions o = Options(Linkage::kSingle, 0.5, 5);
  o.cut_at_largest_gap = true;
  const ClusteringResult r = ClusterPoints(X, o);
  EXPECT_EQ(r.sizes, (std::vector<int>{24, 16}));
  EXPECT_EQ(r.num_outliers, 1);
  EXPECT_NEAR(r.cut, 0.5 * (0.98 + 7.98), 1e-9);  // blob edges 0.98 and 7.98 apart
  // The given cut (0.5) keeps the five blobs apart.
  o.cut_at_largest_gap = false;
  EXPECT_EQ(ClusterPoints(X, o).num_clusters(), 5);
  // Ward: the same two groups at the widest gap.
  o.linkage = Linkage::kWard;
  o.cut_at_largest_gap = true;
  EXPECT_EQ(ClusterPoints(X, o).sizes, (std::vector<int>{24, 16}));
}

TEST(ClusteringTest, EmptySingleAndDuplicatePoints) {
  const ClusteringResult empty = ClusterPoints(Eigen::MatrixXd(6, 0), ClusteringOptions());
  EXPECT_TRUE(empty.labels.empty());
  EXPECT_EQ(empty.num_clusters(), 0);
  const ClusteringResult one =
      ClusterPoints(Eigen::MatrixXd::Ones(6, 1), Options(Linkage::kSingle, 1.0));
  EXPECT_EQ(one.labels, std::vector<int>{0});
  EXPECT_TRUE(one.dendrogram.empty());
  const ClusteringResult dropped =
      ClusterPoints(Eigen::MatrixXd::Ones(6, 1), Options(Linkage::kSingle, 1.0, 2));
  EXPECT_EQ(dropped.labels, std::vector<int>{-1});
  EXPECT_EQ(dropped.num_outliers, 1);
  for (const Linkage linkage : {Linkage::kSingle, Linkage::kAverage, Linkage::kComplete}) {
    const ClusteringResult same =
        ClusterPoints(Eigen::MatrixXd::Ones(2, 7), Options(linkage, 1e-9));
    EXPECT_EQ(same.num_clusters(), 1) << ToString(linkage);
    EXPECT_EQ(same.sizes, std::vector<int>{7});
    EXPECT_EQ(same.dendrogram.back().distance, 0.0);
  }
}

// Three 6-D Gaussian blobs (σ = 0.02, 100, 80 and 60 points, centres ≥ 0.8 apart) and 12
// scattered points ≥ 0.4 from every centre and ≥ 0.3 from each other. Within a blob the
// farthest pair is ≈ 0.2 at most, blob to outlier ≥ 0.4 − 0.12 (a 6σ point): every linkage cut
// at 0.25 keeps each blob whole and each outlier alone, and min size 5 drops the outliers.
TEST(ClusteringTest, ThreeBlobsAndOutliers) {
  std::mt19937 rng(TestSeed());
  std::normal_distribution<double> noise(0.0, 0.02);
  std::uniform_real_distribution<double> box(-1.0, 2.0);
  using Vector6d = Eigen::Matrix<double, 6, 1>;
  const std::vector<Vector6d> centres = {Vector6d::Zero(), 0.8 * Vector6d::Unit(0),
                                         0.8 * Vector6d::Unit(1) + 0.5 * Vector6d::Unit(4)};
  const std::vector<int> counts = {100, 80, 60};
  std::vector<Vector6d> points;
  std::vector<int> truth;
  // Interleave the blobs so that cluster membership is not just index ranges.
  for (int i = 0; i < 100; ++i) {
    for (int b = 0; b < 3; ++b) {
      if (i >= counts[b]) continue;
      Vector6d p = centres[b];
      for (int d = 0; d < 6; ++d) p[d] += noise(rng);
      points.push_back(p);
      truth.push_back(b);
    }
  }
  int outliers = 0;
  while (outliers < 12) {
    Vector6d p;
    for (int d = 0; d < 6; ++d) p[d] = box(rng);
    bool far = true;
    for (const Vector6d& c : centres) far = far && (p - c).norm() >= 0.4;
    for (size_t i = 0; i < points.size(); ++i) {
      if (truth[i] == -1) far = far && (p - points[i]).norm() >= 0.3;
    }
    if (!far) continue;
    points.insert(points.begin() + static_cast<std::ptrdiff_t>(7 * outliers), p);
    truth.insert(truth.begin() + 7 * outliers, -1);
    ++outliers;
  }
  Eigen::MatrixXd X(6, static_cast<Eigen::Index>(points.size()));
  for (size_t i = 0; i < points.size(); ++i) X.col(static_cast<Eigen::Index>(i)) = points[i];

  for (const Linkage linkage : {Linkage::kSingle, Linkage::kAverage, Linkage::kComplete}) {
    SCOPED_TRACE(ToString(linkage));
    const ClusteringResult r = ClusterPoints(X, Options(linkage, 0.25, 5));
    ASSERT_EQ(r.num_clusters(), 3);
    EXPECT_EQ(r.sizes, (std::vector<int>{100, 80, 60}));  // largest first
    EXPECT_EQ(r.num_outliers, 12);
    EXPECT_EQ(r.num_dropped_clusters, 12);
    for (size_t i = 0; i < points.size(); ++i) {
      EXPECT_EQ(r.labels[i], truth[i]) << "point " << i;  // blob b has the b-th largest size
    }
    for (int b = 0; b < 3; ++b) {
      EXPECT_LT((r.means[b] - centres[b]).norm(), 0.02) << "blob " << b;
    }
  }
}

// A basket handle: a top bar (x ∈ [−0.15, 0.15] m at z = 0.30) and two side bars (x = ±0.15,
// z ∈ [0, 0.30]), as hand positions sampled along them with 2 mm noise. Grasps near the two
// bends are infeasible, so the samples stop 5 cm short of each corner: bar ends are ≥ 7 cm
// apart (√(0.05² + 0.05²)), while 250 samples on a 0.20 m bar leave gaps of a few mm. Single
// linkage cut at 2.5 cm follows each bar and splits at the bends: three clusters.
TEST(ClusteringTest, BasketHandleGivesThreeBars) {
  std::mt19937 rng(TestSeed());
  std::normal_distribution<double> noise(0.0, 0.002);
  std::uniform_real_distribution<double> along(0.0, 1.0);
  std::vector<Eigen::Vector3d> points;
  std::vector<int> bar;
  for (int i = 0; i < 750; ++i) {
    const int b = i % 3;  // 0 top, 1 left, 2 right
    const double t = along(rng);
    Eigen::Vector3d p;
    if (b == 0) p = Eigen::Vector3d(-0.10 + 0.20 * t, 0.0, 0.30);
    if (b == 1) p = Eigen::Vector3d(-0.15, 0.0, 0.05 + 0.20 * t);
    if (b == 2) p = Eigen::Vector3d(0.15, 0.0, 0.05 + 0.20 * t);
    for (int d = 0; d < 3; ++d) p[d] += noise(rng);
    points.push_back(p);
    bar.push_back(b);
  }
  Eigen::MatrixXd X(3, static_cast<Eigen::Index>(points.size()));
  for (size_t i = 0; i < points.size(); ++i) X.col(static_cast<Eigen::Index>(i)) = points[i];
  const ClusteringResult r = ClusterPoints(X, Options(Linkage::kSingle, 0.025, 20));
  ASSERT_EQ(r.num_clusters(), 3);
  EXPECT_EQ(r.num_outliers, 0);
  // Each cluster is exactly one bar.
  Partition expected(3);
  for (size_t i = 0; i < bar.size(); ++i) expected[bar[i]].push_back(static_cast<int>(i));
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(ToPartition(r.labels), expected);
  // The top bar's mean is its centre; the side bars' are at mid height, left and right.
  for (int c = 0; c < 3; ++c) {
    const Eigen::VectorXd& m = r.means[c];
    const bool top = std::abs(m[0]) < 0.02 && std::abs(m[2] - 0.30) < 0.01;
    const bool side = std::abs(std::abs(m[0]) - 0.15) < 0.01 && std::abs(m[2] - 0.15) < 0.02;
    EXPECT_TRUE(top || side) << m.transpose();
  }
  // Too large a cut bridges the bends: one cluster.
  EXPECT_EQ(ClusterPoints(X, Options(Linkage::kSingle, 0.08, 20)).num_clusters(), 1);
}

// Task-map sizes (the paper uses 1000 grasps): N = 1000 and 3000 poses in 6-D. The bound is
// loose on purpose (a shared 2-core machine, any build type) but catches an O(N³) method,
// which would take minutes at N = 3000.
TEST(ClusteringTest, RunsQuicklyAtTaskMapSizes) {
  std::mt19937 rng(TestSeed());
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (const int n : {1000, 3000}) {
    Eigen::MatrixXd X(6, n);
    for (int i = 0; i < n; ++i) {
      for (int d = 0; d < 6; ++d) X(d, i) = uniform(rng);
    }
    for (const Linkage linkage : {Linkage::kSingle, Linkage::kAverage, Linkage::kComplete}) {
      const auto start = std::chrono::steady_clock::now();
      const ClusteringResult r = ClusterPoints(X, Options(linkage, 0.2, 10));
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::cout << "N = " << n << ", " << ToString(linkage) << " linkage: " << seconds * 1e3
                << " ms, " << r.num_clusters() << " clusters, " << r.num_outliers << " outliers\n";
      EXPECT_EQ(static_cast<int>(r.dendrogram.size()), n - 1);
      EXPECT_LT(seconds, 5.0) << "N = " << n << ", " << ToString(linkage);
    }
  }
}

}  // namespace
}  // namespace fg::planning
