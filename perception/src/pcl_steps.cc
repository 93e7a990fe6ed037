// PCL's part of the pipeline: outlier removal, RANSAC plane, Euclidean clustering, 3-D convex
// hull. One of the two translation units of fg::perception that include PCL headers (the other
// is cloud_io.cc); all on pcl::PointXYZ.

#include "pcl_steps.h"

// PCL's algorithms compiled here from its templates instead of taken from its precompiled
// libraries: libpcl_segmentation, _surface, _filters, _search and _sample_consensus are large
// and bound at load time (BIND_NOW), which cost every process that links fg::perception about
// 130 ms at start-up. Only the classes used are instantiated (one model, one estimator).
#define PCL_NO_PRECOMPILE
#include <pcl/PointIndices.h>
#include <pcl/Vertices.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/ransac.h>
#include <pcl/sample_consensus/sac_model_perpendicular_plane.h>
#include <pcl/sample_consensus/sac_model_plane.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/surface/convex_hull.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "fg/models/error.h"

namespace fg::perception::internal {
namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr ToPcl(const std::vector<Eigen::Vector3f>& points) {
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->resize(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    (*cloud)[i].x = points[i].x();
    (*cloud)[i].y = points[i].y();
    (*cloud)[i].z = points[i].z();
  }
  cloud->width = static_cast<std::uint32_t>(points.size());
  cloud->height = 1;
  cloud->is_dense = true;
  return cloud;
}

}  // namespace

std::vector<int> StatisticalOutlierInliers(const std::vector<Eigen::Vector3f>& points, int k,
                                           double stddev_mul) {
  FG_DEMAND(k >= 1 && stddev_mul > 0.0);
  std::vector<int> kept;
  if (static_cast<int>(points.size()) <= k) {
    // Too few points for k neighbours: nothing can be called an outlier.
    kept.resize(points.size());
    for (size_t i = 0; i < points.size(); ++i) kept[i] = static_cast<int>(i);
    return kept;
  }
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
  sor.setInputCloud(ToPcl(points));
  sor.setMeanK(k);
  sor.setStddevMulThresh(stddev_mul);
  pcl::Indices indices;
  sor.filter(indices);
  kept.assign(indices.begin(), indices.end());
  std::sort(kept.begin(), kept.end());
  return kept;
}

PlaneRansac SegmentPlane(const std::vector<Eigen::Vector3f>& points, double distance_m,
                         int max_iterations, const Eigen::Vector3d& axis_W, double max_tilt_rad) {
  PlaneRansac result;
  if (points.size() < 3) return result;
  {
    // Points along one line (or at one point) span no plane: every RANSAC sample would be
    // degenerate (and PCL says so on stderr for each).
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3f& p : points) mean += p.cast<double>();
    mean /= static_cast<double>(points.size());
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
    for (const Eigen::Vector3f& p : points) {
      const Eigen::Vector3d d = p.cast<double>() - mean;
      covariance.noalias() += d * d.transpose();
    }
    covariance /= static_cast<double>(points.size());
    const Eigen::Vector3d spread = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(covariance, Eigen::EigenvaluesOnly).eigenvalues();
    if (!(std::sqrt(std::max(spread[1], 0.0)) > 0.25 * distance_m)) {
      result.collinear = true;
      return result;
    }
  }
  // What pcl::SACSegmentation does for RANSAC with optimized coefficients, with its one model
  // and one estimator instead of all of them: the model deterministic (its fixed seed), RANSAC
  // to probability 0.99, then a least-squares refit to the inliers and the inliers selected again.
  const auto cloud = ToPcl(points);
  pcl::SampleConsensusModelPlane<pcl::PointXYZ>::Ptr model;
  if (axis_W.squaredNorm() > 0.0) {
    // A plane perpendicular to the axis, i.e. whose normal is (anti-)parallel to it.
    auto perpendicular =
        std::make_shared<pcl::SampleConsensusModelPerpendicularPlane<pcl::PointXYZ>>(cloud, false);
    perpendicular->setAxis(axis_W.normalized().cast<float>());
    perpendicular->setEpsAngle(max_tilt_rad);
    model = perpendicular;
  } else {
    model = std::make_shared<pcl::SampleConsensusModelPlane<pcl::PointXYZ>>(cloud, false);
  }
  pcl::RandomSampleConsensus<pcl::PointXYZ> ransac(model, distance_m);
  ransac.setMaxIterations(max_iterations);
  ransac.setProbability(0.99);
  if (!ransac.computeModel(0)) return result;
  pcl::Indices inliers;
  ransac.getInliers(inliers);
  Eigen::VectorXf coefficients(4), refined(4);
  ransac.getModelCoefficients(coefficients);
  model->optimizeModelCoefficients(inliers, coefficients, refined);
  model->selectWithinDistance(refined, distance_m, inliers);
  if (inliers.empty() || refined.size() != 4) return result;
  const Eigen::Vector4d c = refined.cast<double>();
  const double norm = c.head<3>().norm();
  if (!(norm > 0.0) || !c.allFinite()) return result;
  result.found = true;
  result.coefficients = c / norm;
  result.inliers.assign(inliers.begin(), inliers.end());
  std::sort(result.inliers.begin(), result.inliers.end());
  return result;
}

std::vector<std::vector<int>> EuclideanClusters(const std::vector<Eigen::Vector3f>& points,
                                                double tolerance_m, int min_size, int max_size) {
  std::vector<std::vector<int>> clusters;
  if (points.empty()) return clusters;
  const auto cloud = ToPcl(points);
  auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>(false);
  tree->setInputCloud(cloud);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(tolerance_m);
  ec.setMinClusterSize(min_size);
  ec.setMaxClusterSize(max_size);
  ec.setSearchMethod(tree);
  ec.setInputCloud(cloud);
  std::vector<pcl::PointIndices> found;
  ec.extract(found);
  clusters.reserve(found.size());
  for (const pcl::PointIndices& f : found) {
    clusters.emplace_back(f.indices.begin(), f.indices.end());
    std::sort(clusters.back().begin(), clusters.back().end());
  }
  std::stable_sort(clusters.begin(), clusters.end(),
                   [](const auto& a, const auto& b) { return a.size() > b.size(); });
  return clusters;
}

bool ConvexHull3D(const std::vector<Eigen::Vector3d>& points, models::TriangleMesh* mesh) {
  FG_DEMAND(mesh != nullptr);
  mesh->vertices.clear();
  mesh->triangles.clear();
  if (points.size() < 4) return false;
  // qhull fails loudly on flat input: check the spread in the thinnest direction first.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : points) cov.noalias() += (p - mean) * (p - mean).transpose();
  cov /= static_cast<double>(points.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  if (!(eig.eigenvalues()(0) > 1e-12)) return false;  // thinner than ~1 µm: degenerate

  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->resize(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d q = points[i] - mean;  // centred: float precision where it matters
    (*cloud)[i].x = static_cast<float>(q.x());
    (*cloud)[i].y = static_cast<float>(q.y());
    (*cloud)[i].z = static_cast<float>(q.z());
  }
  pcl::ConvexHull<pcl::PointXYZ> hull;
  hull.setDimension(3);
  hull.setInputCloud(cloud);
  pcl::PointCloud<pcl::PointXYZ> hull_points;
  std::vector<pcl::Vertices> polygons;
  hull.reconstruct(hull_points, polygons);
  if (hull_points.size() < 4 || polygons.size() < 4) return false;

  mesh->vertices.reserve(hull_points.size());
  Eigen::Vector3d inside = Eigen::Vector3d::Zero();
  for (const pcl::PointXYZ& p : hull_points) {
    mesh->vertices.emplace_back(Eigen::Vector3d(p.x, p.y, p.z) + mean);
    inside += mesh->vertices.back();
  }
  inside /= static_cast<double>(mesh->vertices.size());  // strictly inside a non-flat hull
  mesh->triangles.reserve(polygons.size());
  for (const pcl::Vertices& poly : polygons) {
    if (poly.vertices.size() != 3) continue;
    Eigen::Vector3i t(static_cast<int>(poly.vertices[0]), static_cast<int>(poly.vertices[1]),
                      static_cast<int>(poly.vertices[2]));
    const Eigen::Vector3d& a = mesh->vertices[t[0]];
    const Eigen::Vector3d& b = mesh->vertices[t[1]];
    const Eigen::Vector3d& c = mesh->vertices[t[2]];
    if ((b - a).cross(c - a).dot(a - inside) < 0.0) std::swap(t[1], t[2]);  // face outward
    mesh->triangles.push_back(t);
  }
  mesh->source = "convex hull";
  return mesh->triangles.size() >= 4;
}

}  // namespace fg::perception::internal
