#pragma once
// Outlier removal and Euclidean clustering answered by nanoflann's k-d tree: the same results
// as the PCL versions in pcl_steps.h, several times faster (PCL's FLANN wrapper allocates and
// maps indices on every query). Internal to fg::perception.

#include <Eigen/Core>
#include <vector>

namespace fg::perception::internal {

// As StatisticalOutlierInliers in pcl_steps.h: indices (ascending) of the points whose mean
// distance to their k nearest neighbours is at most μ + stddev_mul · σ over all points.
std::vector<int> StatisticalOutlierInliersKdTree(const std::vector<Eigen::Vector3f>& points, int k,
                                                 double stddev_mul);

// As EuclideanClusters in pcl_steps.h: connected components under "within tolerance_m",
// those of min_size..max_size points, largest first, each with ascending indices.
std::vector<std::vector<int>> EuclideanClustersKdTree(const std::vector<Eigen::Vector3f>& points,
                                                      double tolerance_m, int min_size,
                                                      int max_size);

}  // namespace fg::perception::internal
