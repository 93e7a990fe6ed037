#include "fg/planning/clustering.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numeric>

#include "fg/models/error.h"

namespace fg::planning {
namespace {

// A merge as the algorithms produce it: two representative point indices (any member of each
// cluster) and the linkage distance.
struct RawMerge {
  int u = 0;
  int v = 0;
  double distance = 0.0;
};

class UnionFind {
 public:
  explicit UnionFind(int n) : parent_(n), size_(n, 1) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  int Find(int x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];  // path halving
      x = parent_[x];
    }
    return x;
  }
  // Returns the new root.
  int Union(int a, int b) {
    a = Find(a);
    b = Find(b);
    if (a == b) return a;
    if (size_[a] < size_[b]) std::swap(a, b);
    parent_[b] = a;
    size_[a] += size_[b];
    return a;
  }
  int Size(int x) { return size_[Find(x)]; }

 private:
  std::vector<int> parent_;
  std::vector<int> size_;
};

// Plain loops over the column-major storage: for k = 6 this is several times faster than a
// dynamic-size Eigen expression per pair.
double SquaredDistance(const Eigen::MatrixXd& X, int i, int j) {
  const Eigen::Index k = X.rows();
  const double* a = X.data() + i * k;
  const double* b = X.data() + j * k;
  double sum = 0.0;
  for (Eigen::Index d = 0; d < k; ++d) {
    const double diff = a[d] - b[d];
    sum += diff * diff;
  }
  return sum;
}

// Single linkage: the minimum spanning tree by Prim's algorithm on the complete graph, one
// O(N) sweep per added point. The MST edges, sorted, are exactly the single-linkage merges.
std::vector<RawMerge> SingleLinkage(const Eigen::MatrixXd& X) {
  const int n = static_cast<int>(X.cols());
  std::vector<RawMerge> merges;
  if (n < 2) return merges;
  merges.reserve(n - 1);
  std::vector<double> best(n, std::numeric_limits<double>::infinity());  // squared
  std::vector<int> nearest(n, -1);
  std::vector<int> outside(n - 1);  // points not yet in the tree
  std::iota(outside.begin(), outside.end(), 1);
  int current = 0;
  while (!outside.empty()) {
    size_t pick = 0;
    for (size_t k = 0; k < outside.size(); ++k) {
      const int j = outside[k];
      const double d = SquaredDistance(X, current, j);
      if (d < best[j]) {
        best[j] = d;
        nearest[j] = current;
      }
      if (best[j] < best[outside[pick]] || (best[j] == best[outside[pick]] && j < outside[pick])) {
        pick = k;
      }
    }
    const int j = outside[pick];
    merges.push_back({nearest[j], j, std::sqrt(best[j])});
    outside[pick] = outside.back();
    outside.pop_back();
    current = j;
  }
  return merges;
}

// Condensed upper triangle of the symmetric distance matrix: N(N−1)/2 doubles. Measured at
// N = 3000, halving the memory of a full matrix (fewer pages to fault in) saves more time than
// the full matrix's contiguous rows would.
class CondensedMatrix {
 public:
  explicit CondensedMatrix(int n)
      : n_(n), data_(static_cast<size_t>(n) * static_cast<size_t>(n - 1) / 2) {}
  double& operator()(int i, int j) { return data_[Index(i, j)]; }
  // Row i's entries (i, j) for j > i are contiguous from here.
  double* UpperRow(int i) { return data_.data() + Index(i, i + 1); }

 private:
  size_t Index(int i, int j) const {
    if (i > j) std::swap(i, j);
    const size_t si = static_cast<size_t>(i);
    return si * static_cast<size_t>(n_) - si * (si + 1) / 2 + static_cast<size_t>(j - i - 1);
  }
  int n_;
  std::vector<double> data_;
};

// Average, complete and Ward linkage by the nearest-neighbour chain (all are reducible, so
// merging reciprocal nearest neighbours in any order yields the same hierarchy), Lance–Williams
// updates. Ward works on squared distances throughout (the chain compares them just as well)
// and reports the square root.
std::vector<RawMerge> ChainLinkage(const Eigen::MatrixXd& X, Linkage linkage) {
  const bool ward = linkage == Linkage::kWard;
  const int n = static_cast<int>(X.cols());
  std::vector<RawMerge> merges;
  if (n < 2) return merges;
  merges.reserve(n - 1);
  CondensedMatrix D(n);
  for (int i = 0; i + 1 < n; ++i) {
    double* row = D.UpperRow(i);
    for (int j = i + 1; j < n; ++j) {
      const double d2 = SquaredDistance(X, i, j);
      row[j - i - 1] = ward ? d2 : std::sqrt(d2);
    }
  }
  std::vector<int> size(n, 1);
  std::vector<int> active(n);  // compact list of live cluster slots
  std::iota(active.begin(), active.end(), 0);
  std::vector<int> position(n);  // slot → index in `active`
  std::iota(position.begin(), position.end(), 0);
  std::vector<int> chain;
  chain.reserve(n);

  while (active.size() > 1) {
    if (chain.empty()) chain.push_back(active.front());
    int a = 0;
    int b = 0;
    double d_ab = 0.0;
    while (true) {
      a = chain.back();
      const bool has_previous = chain.size() >= 2;
      b = has_previous ? chain[chain.size() - 2] : -1;
      d_ab = has_previous ? D(a, b) : std::numeric_limits<double>::infinity();
      // Keeping the previous chain element on ties guarantees termination.
      for (const int x : active) {
        if (x == a) continue;
        const double d = D(a, x);
        if (d < d_ab) {
          d_ab = d;
          b = x;
        }
      }
      if (has_previous && b == chain[chain.size() - 2]) break;
      chain.push_back(b);
    }
    chain.pop_back();
    chain.pop_back();
    merges.push_back({a, b, ward ? std::sqrt(d_ab) : d_ab});

    // The merged cluster lives on in slot b; slot a retires.
    const double na = size[a];
    const double nb = size[b];
    for (const int x : active) {
      if (x == a || x == b) continue;
      const double dax = D(a, x);
      const double dbx = D(b, x);
      if (linkage == Linkage::kComplete) {
        D(b, x) = std::max(dax, dbx);
      } else if (ward) {
        // Squared Ward distance of (a ∪ b) to x from those of a and b (Lance–Williams).
        const double nx = size[x];
        D(b, x) = ((na + nx) * dax + (nb + nx) * dbx - nx * d_ab) / (na + nb + nx);
      } else {
        D(b, x) = (na * dax + nb * dbx) / (na + nb);
      }
    }
    size[b] += size[a];
    const int pa = position[a];
    active[pa] = active.back();
    position[active[pa]] = pa;
    active.pop_back();
  }
  return merges;
}

}  // namespace

const char* ToString(Linkage linkage) {
  switch (linkage) {
    case Linkage::kSingle:
      return "single";
    case Linkage::kAverage:
      return "average";
    case Linkage::kComplete:
      return "complete";
    case Linkage::kWard:
      return "ward";
  }
  return "?";
}

bool ClusteringOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& message) {
    if (why != nullptr) *why = message;
    return false;
  };
  if (linkage != Linkage::kSingle && linkage != Linkage::kAverage &&
      linkage != Linkage::kComplete && linkage != Linkage::kWard) {
    return fail("linkage is not one of single, average, complete, ward");
  }
  if (!(cut_distance > 0.0) || !std::isfinite(cut_distance)) {
    return fail(internal::Concat("cut_distance = ", cut_distance, " must be finite and > 0"));
  }
  if (min_cluster_size < 1) {
    return fail(internal::Concat("min_cluster_size = ", min_cluster_size, " must be ≥ 1"));
  }
  for (Eigen::Index d = 0; d < weights.size(); ++d) {
    if (!(weights[d] >= 0.0) || !std::isfinite(weights[d])) {
      return fail(internal::Concat("weights[", d, "] = ", weights[d], " must be finite and ≥ 0"));
    }
  }
  return true;
}

ClusteringResult ClusterPoints(const Eigen::Ref<const Eigen::MatrixXd>& points,
                               const ClusteringOptions& options) {
  std::string why;
  FG_THROW_UNLESS(options.IsValid(&why), "ClusteringOptions: ", why);
  const Eigen::Index k = points.rows();
  const Eigen::Index n_points = points.cols();
  FG_THROW_UNLESS(k >= 1 || n_points == 0, "ClusterPoints: points have dimension 0");
  FG_THROW_UNLESS(options.weights.size() == 0 || options.weights.size() == k,
                  "ClusterPoints: ", options.weights.size(), " weights for points of dimension ",
                  k);
  FG_THROW_UNLESS(points.allFinite(), "ClusterPoints: a coordinate is not finite");
  FG_THROW_UNLESS(n_points <= std::numeric_limits<int>::max() / 2, "ClusterPoints: ", n_points,
                  " points is too many");
  FG_THROW_UNLESS(options.linkage == Linkage::kSingle || n_points <= kMaxPointsForMatrixLinkage,
                  "ClusterPoints: ", ToString(options.linkage),
                  " linkage keeps an N² matrix; N = ", n_points, " exceeds ",
                  kMaxPointsForMatrixLinkage, " (use single linkage or subsample)");
  const int n = static_cast<int>(n_points);

  ClusteringResult result;
  result.labels.assign(n, -1);
  if (n == 0) return result;

  // Weighted metric as a plain Euclidean one on scaled coordinates.
  Eigen::MatrixXd X = points;
  if (options.weights.size() == k) {
    X = options.weights.cwiseSqrt().asDiagonal() * X;
  }
  std::vector<RawMerge> merges =
      options.linkage == Linkage::kSingle ? SingleLinkage(X) : ChainLinkage(X, options.linkage);
  // For reducible linkages the hierarchy is the merges in order of distance; stable, so equal
  // distances keep the order in which the algorithm found them (children before parents).
  std::stable_sort(merges.begin(), merges.end(),
                   [](const RawMerge& l, const RawMerge& r) { return l.distance < r.distance; });

  // Dendrogram with SciPy node numbering; the distances of the significant merges.
  UnionFind hierarchy(n);
  std::vector<int> node_of_root(n);
  std::iota(node_of_root.begin(), node_of_root.end(), 0);
  std::vector<double> significant;
  result.dendrogram.reserve(merges.size());
  for (size_t t = 0; t < merges.size(); ++t) {
    const RawMerge& m = merges[t];
    const int ru = hierarchy.Find(m.u);
    const int rv = hierarchy.Find(m.v);
    FG_DEMAND(ru != rv);
    if (std::min(hierarchy.Size(ru), hierarchy.Size(rv)) >= options.min_cluster_size) {
      significant.push_back(m.distance);
    }
    ClusterMerge merge;
    merge.a = std::min(node_of_root[ru], node_of_root[rv]);
    merge.b = std::max(node_of_root[ru], node_of_root[rv]);
    merge.distance = m.distance;
    const int root = hierarchy.Union(ru, rv);
    merge.size = hierarchy.Size(root);
    node_of_root[root] = n + static_cast<int>(t);
    result.dendrogram.push_back(merge);
  }

  // The cut: given, or in the middle of the widest gap between significant merges (the
  // lowest such gap on ties, i.e. the more clusters).
  result.cut = options.cut_distance;
  if (options.cut_at_largest_gap && significant.size() >= 2) {
    double widest = -1.0;
    for (size_t j = 0; j + 1 < significant.size(); ++j) {
      const double gap = significant[j + 1] - significant[j];
      if (gap > widest) {
        widest = gap;
        result.cut = 0.5 * (significant[j] + significant[j + 1]);
      }
    }
  }
  UnionFind flat(n);
  for (const RawMerge& m : merges) {
    if (m.distance <= result.cut) flat.Union(m.u, m.v);
  }

  // Components of the cut, ordered by size (largest first), then by lowest member.
  std::vector<int> component_of_root(n, -1);
  std::vector<int> component_size;
  std::vector<int> component_first;
  std::vector<int> component(n);
  for (int i = 0; i < n; ++i) {
    const int r = flat.Find(i);
    if (component_of_root[r] < 0) {
      component_of_root[r] = static_cast<int>(component_size.size());
      component_size.push_back(0);
      component_first.push_back(i);
    }
    component[i] = component_of_root[r];
    ++component_size[component[i]];
  }
  std::vector<int> order(component_size.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int l, int r) {
    if (component_size[l] != component_size[r]) return component_size[l] > component_size[r];
    return component_first[l] < component_first[r];
  });
  std::vector<int> label_of_component(component_size.size(), -1);
  for (const int c : order) {
    if (component_size[c] >= options.min_cluster_size) {
      label_of_component[c] = static_cast<int>(result.sizes.size());
      result.sizes.push_back(component_size[c]);
    } else {
      ++result.num_dropped_clusters;
    }
  }
  result.means.assign(result.sizes.size(), Eigen::VectorXd::Zero(k));
  for (int i = 0; i < n; ++i) {
    const int label = label_of_component[component[i]];
    result.labels[i] = label;
    if (label < 0) {
      ++result.num_outliers;
    } else {
      result.means[label] += points.col(i);
    }
  }
  for (size_t c = 0; c < result.means.size(); ++c) result.means[c] /= result.sizes[c];
  return result;
}

}  // namespace fg::planning
