#pragma once
/// @file
/// Euclidean agglomerative hierarchical clustering (paper §II-B): the task map's grasps are
/// split into qualitatively different regions (e.g. the basket's top bar and two side bars)
/// without giving the number of clusters beforehand. The full hierarchy is built with the
/// single, average (UPGMA), complete or Ward linkage, cut at a linkage distance or in the
/// hierarchy's widest gap, and clusters below a minimum size are dropped as outliers.
///
/// Algorithms: single linkage from Prim's minimum spanning tree on the implicit complete graph
/// (O(N²) time, O(N) memory, the same hierarchy as SLINK); average and complete linkage by the
/// nearest-neighbour chain with Lance–Williams updates on a condensed distance matrix (O(N²)
/// time and memory; 36 MB for N = 3000, N ≤ 10000 accepted); Ward the same on squared
/// distances. All are exact, not approximations.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace fg::planning {

/// Average, complete and Ward linkage keep N(N−1)/2 doubles (36 MB at N = 3000, 400 MB at
/// this size): ClusterPoints refuses more points for them.
inline constexpr int kMaxPointsForMatrixLinkage = 10000;

enum class Linkage {
  kSingle,    ///< distance of the closest pair of members (chains along elongated regions)
  kAverage,   ///< mean distance over all pairs of members (UPGMA)
  kComplete,  ///< distance of the farthest pair of members (compact clusters)
  /// Ward's minimum variance: √(2 n_a n_b / (n_a + n_b)) ‖c_a − c_b‖ for centroids c and
  /// sizes n, the merge that least increases the within-cluster sum of squares (as SciPy's
  /// "ward"). Distances grow with the clusters' sizes, so a fixed cut suits one map size only;
  /// cut_at_largest_gap does not depend on it.
  kWard,
};
const char* ToString(Linkage linkage);

struct ClusteringOptions {
  Linkage linkage = Linkage::kSingle;
  /// Flat clusters are what the hierarchy holds after every merge at a linkage distance
  /// ≤ cut_distance, (0, ∞), in the weighted metric's units (for hand poses, metres when
  /// the position weights are 1). Unused when the cut is at the largest gap (below).
  double cut_distance = 0.05;
  /// Cut in the middle of the widest gap between consecutive distances of the significant
  /// merges (those joining two nodes of ≥ min_cluster_size points each, so outliers joining
  /// late do not count): the number of clusters the hierarchy separates most clearly, at
  /// least two. With fewer than two significant merges the cut is cut_distance.
  bool cut_at_largest_gap = false;
  /// Clusters with fewer points are outliers (label −1), [1, ∞).
  int min_cluster_size = 10;
  /// Per-dimension weights w_d ≥ 0 of the metric d(x, y)² = Σ_d w_d (x_d − y_d)² (a diagonal
  /// W_map, as in the proximity cost (18)); empty = all 1. Must match the points' dimension.
  Eigen::VectorXd weights;

  bool IsValid(std::string* why) const;
};

/// One merge of the hierarchy, numbered like SciPy's linkage matrix: points are nodes
/// 0 … N−1, merge t creates node N + t.
struct ClusterMerge {
  int a = 0;              ///< first child node (the smaller id)
  int b = 0;              ///< second child node
  double distance = 0.0;  ///< linkage distance at which they merge, non-decreasing in t
  int size = 0;           ///< points in the new node
};

struct ClusteringResult {
  /// Per point: cluster index in [0, sizes.size()) or −1 for an outlier. Clusters are ordered
  /// by size, largest first (ties: the one holding the lower point index first).
  std::vector<int> labels;
  std::vector<int> sizes;                ///< points per cluster
  std::vector<Eigen::VectorXd> means;    ///< per cluster, unweighted mean of its points (k)
  int num_outliers = 0;                  ///< points labelled −1
  int num_dropped_clusters = 0;          ///< clusters below min_cluster_size
  std::vector<ClusterMerge> dendrogram;  ///< the N − 1 merges, by non-decreasing distance
  double cut = 0.0;  ///< the linkage distance the flat clusters were cut at (options' or the gap's)

  int num_clusters() const { return static_cast<int>(sizes.size()); }
};

/// Clusters N points (the columns of the k × N matrix `points`, any k ≥ 1).
/// N = 0 gives an empty result. Deterministic; thread-safe.
/// @throws InputError if options are invalid, the weights do not have k entries, or a
/// coordinate is not finite.
ClusteringResult ClusterPoints(const Eigen::Ref<const Eigen::MatrixXd>& points,
                               const ClusteringOptions& options);

}  // namespace fg::planning
