#pragma once
// The pipeline steps that PCL does for fg::perception, behind a PCL-free interface so that
// PCL's headers are compiled in pcl_steps.cc only. Internal to the library.

#include <Eigen/Core>
#include <vector>

#include "fg/models/kinematic_model.h"

namespace fg::perception::internal {

// Statistical outlier removal (pcl::StatisticalOutlierRemoval): the indices, ascending, of the
// points whose mean distance to their k nearest neighbours is at most μ + stddev_mul · σ.
std::vector<int> StatisticalOutlierInliers(const std::vector<Eigen::Vector3f>& points, int k,
                                           double stddev_mul);

struct PlaneRansac {
  bool found = false;
  Eigen::Vector4d coefficients = Eigen::Vector4d(0, 0, 1, 0);  // (a, b, c) unit
  std::vector<int> inliers;                                    // ascending
  bool collinear = false;  // the points lie along a line (or at a point): no plane was sought
};

// The plane with most inliers within distance_m, by RANSAC (pcl::SACSegmentation with refined
// coefficients). With a non-zero axis_W the normal must be within max_tilt_rad of it.
PlaneRansac SegmentPlane(const std::vector<Eigen::Vector3f>& points, double distance_m,
                         int max_iterations, const Eigen::Vector3d& axis_W, double max_tilt_rad);

// Euclidean clusters (pcl::EuclideanClusterExtraction) of `points`: indices per cluster,
// largest cluster first.
std::vector<std::vector<int>> EuclideanClusters(const std::vector<Eigen::Vector3f>& points,
                                                double tolerance_m, int min_size, int max_size);

// 3-D convex hull (pcl::ConvexHull, qhull) as a mesh with outward counter-clockwise triangles.
// Returns false (and an empty mesh) for fewer than 4 points or degenerate (coplanar) ones.
bool ConvexHull3D(const std::vector<Eigen::Vector3d>& points, models::TriangleMesh* mesh);

}  // namespace fg::perception::internal
