#include "fg/perception/point_cloud.h"

#include <cmath>
#include <string>

#include "fg/models/error.h"

namespace fg::perception {

PointCloud PointCloud::Unorganized(std::vector<Eigen::Vector3f> points) {
  PointCloud cloud;
  cloud.width = static_cast<int>(points.size());
  cloud.height = points.empty() ? 0 : 1;
  cloud.points = std::move(points);
  return cloud;
}

bool PointCloud::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (width < 0 || height < 0) {
    return fail("cloud width and height must be ≥ 0, got " + std::to_string(width) + " × " +
                std::to_string(height));
  }
  if (static_cast<long long>(width) * height != static_cast<long long>(points.size())) {
    return fail("cloud of " + std::to_string(width) + " × " + std::to_string(height) + " has " +
                std::to_string(points.size()) + " points");
  }
  if (!colors.empty() && colors.size() != points.size()) {
    return fail("cloud has " + std::to_string(colors.size()) + " colours for " +
                std::to_string(points.size()) + " points");
  }
  return true;
}

PointCloud TransformCloud(const PointCloud& cloud_S, const Eigen::Isometry3d& X_WS) {
  std::string why;
  FG_THROW_UNLESS(cloud_S.IsValid(&why), "TransformCloud: ", why);
  FG_THROW_UNLESS(X_WS.matrix().allFinite(), "TransformCloud: the sensor pose is not finite");
  PointCloud out = cloud_S;
  const Eigen::Matrix3f R = X_WS.linear().cast<float>();
  const Eigen::Vector3f t = X_WS.translation().cast<float>();
  for (Eigen::Vector3f& p : out.points) {
    if (p.allFinite()) p = R * p + t;  // invalid points keep their NaN or ∞
  }
  return out;
}

int CountFinite(const PointCloud& cloud) {
  int n = 0;
  for (const Eigen::Vector3f& p : cloud.points) n += p.allFinite() ? 1 : 0;
  return n;
}

}  // namespace fg::perception
