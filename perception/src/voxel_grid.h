#pragma once
// Voxel down-sampling that remembers, for every input point, the voxel it fell into (PCL's
// VoxelGrid can only do that through a dense leaf layout, too large for a workspace box at
// millimetre voxels). Internal to fg::perception.

#include <Eigen/Core>
#include <vector>

namespace fg::perception::internal {

struct VoxelGrid {
  std::vector<Eigen::Vector3f> centroids;  // one per occupied voxel, in order of first point
  std::vector<int> counts;                 // points per voxel
  std::vector<int> voxel_of_point;         // per input point: index into centroids
};

// Down-samples `points` (all finite) to the centroid of each occupied voxel of edge leaf_m,
// voxels aligned to the points' minimum corner. Replaces *out.
// @throws InputError if the points span more than 2^21 voxels along an axis.
void VoxelDownsample(const std::vector<Eigen::Vector3f>& points, double leaf_m, VoxelGrid* out);

}  // namespace fg::perception::internal
