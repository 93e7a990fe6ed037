#include "neighbors.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <nanoflann.hpp>

#include "fg/models/error.h"

namespace fg::perception::internal {
namespace {

// nanoflann's view of a point vector.
struct PointsAdaptor {
  const std::vector<Eigen::Vector3f>* points;
  size_t kdtree_get_point_count() const { return points->size(); }
  float kdtree_get_pt(size_t i, size_t dim) const { return (*points)[i][static_cast<int>(dim)]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox& /*bb*/) const {
    return false;  // let nanoflann compute it
  }
};

using KdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointsAdaptor>,
                                        PointsAdaptor, 3, std::uint32_t>;

constexpr int kLeafSize = 16;

// Collects the indices within a squared radius, unsorted, into a reused vector.
class IndexCollector {
 public:
  IndexCollector(float radius_sq, std::vector<std::uint32_t>* out)
      : radius_sq_(radius_sq), out_(out) {
    out_->clear();
  }
  size_t size() const { return out_->size(); }
  bool full() const { return true; }
  bool addPoint(float dist_sq, std::uint32_t index) {
    if (dist_sq <= radius_sq_) out_->push_back(index);
    return true;
  }
  float worstDist() const { return radius_sq_; }

 private:
  float radius_sq_;
  std::vector<std::uint32_t>* out_;
};

}  // namespace

std::vector<int> StatisticalOutlierInliersKdTree(const std::vector<Eigen::Vector3f>& points, int k,
                                                 double stddev_mul) {
  FG_DEMAND(k >= 1 && stddev_mul > 0.0);
  const size_t n = points.size();
  std::vector<int> kept;
  if (static_cast<int>(n) <= k) {
    kept.resize(n);
    for (size_t i = 0; i < n; ++i) kept[i] = static_cast<int>(i);
    return kept;
  }
  const PointsAdaptor adaptor{&points};
  const KdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize));
  const size_t kq = static_cast<size_t>(k) + 1;  // the query point finds itself first
  std::vector<std::uint32_t> idx(kq);
  std::vector<float> dist_sq(kq);
  std::vector<float> mean_dist(n);
  double sum = 0.0, sum_sq = 0.0;
  for (size_t i = 0; i < n; ++i) {
    nanoflann::KNNResultSet<float, std::uint32_t> result(kq);
    result.init(idx.data(), dist_sq.data());
    tree.findNeighbors(result, points[i].data(), nanoflann::SearchParams(32, 0.0f, false));
    double s = 0.0;
    for (size_t j = 1; j < result.size(); ++j) s += std::sqrt(static_cast<double>(dist_sq[j]));
    mean_dist[i] = static_cast<float>(s / k);
    sum += mean_dist[i];
    sum_sq += static_cast<double>(mean_dist[i]) * mean_dist[i];
  }
  const double mean = sum / n;
  const double variance = std::max(0.0, (sum_sq - sum * sum / n) / (n - 1.0));
  const double threshold = mean + stddev_mul * std::sqrt(variance);
  kept.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    if (mean_dist[i] <= threshold) kept.push_back(static_cast<int>(i));
  }
  return kept;
}

std::vector<std::vector<int>> EuclideanClustersKdTree(const std::vector<Eigen::Vector3f>& points,
                                                      double tolerance_m, int min_size,
                                                      int max_size) {
  std::vector<std::vector<int>> clusters;
  const size_t n = points.size();
  if (n == 0) return clusters;
  const PointsAdaptor adaptor{&points};
  const KdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize));
  const float radius_sq = static_cast<float>(tolerance_m * tolerance_m);
  std::vector<char> done(n, 0);
  std::vector<std::uint32_t> found;
  std::vector<int> queue;
  for (size_t seed = 0; seed < n; ++seed) {
    if (done[seed]) continue;
    queue.clear();
    queue.push_back(static_cast<int>(seed));
    done[seed] = 1;
    for (size_t head = 0; head < queue.size(); ++head) {  // breadth-first region growing
      IndexCollector collector(radius_sq, &found);
      tree.findNeighbors(collector, points[queue[head]].data(),
                         nanoflann::SearchParams(32, 0.0f, false));
      for (std::uint32_t j : found) {
        if (!done[j]) {
          done[j] = 1;
          queue.push_back(static_cast<int>(j));
        }
      }
    }
    const int size = static_cast<int>(queue.size());
    if (size >= min_size && size <= max_size) {
      clusters.emplace_back(queue.begin(), queue.end());
      std::sort(clusters.back().begin(), clusters.back().end());
    }
  }
  std::stable_sort(clusters.begin(), clusters.end(),
                   [](const auto& a, const auto& b) { return a.size() > b.size(); });
  return clusters;
}

}  // namespace fg::perception::internal
