#include "voxel_grid.h"

#include <cmath>
#include <cstdint>
#include <limits>

#include "fg/models/error.h"

namespace fg::perception::internal {

void VoxelDownsample(const std::vector<Eigen::Vector3f>& points, double leaf_m, VoxelGrid* out) {
  FG_DEMAND(out != nullptr && leaf_m > 0.0);
  out->centroids.clear();
  out->counts.clear();
  out->voxel_of_point.assign(points.size(), -1);
  if (points.empty()) return;

  Eigen::Vector3f lo = points[0], hi = points[0];
  for (const Eigen::Vector3f& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  constexpr int kBits = 21;
  constexpr double kMaxCells = static_cast<double>(1 << kBits) - 1.0;
  const double inv_leaf = 1.0 / leaf_m;
  const Eigen::Vector3d cells = ((hi - lo).cast<double>() * inv_leaf).array().floor();
  FG_THROW_UNLESS(cells.maxCoeff() <= kMaxCells, "voxel_size_m ", leaf_m,
                  " is too small for a cloud spanning ", (hi - lo).maxCoeff(),
                  " m: more than 2^21 voxels along an axis");

  // Open addressing with linear probing; capacity a power of two ≥ 2 n. Keys and voxel
  // indices share one array for locality; the voxel of the previous point is checked first
  // (consecutive points of a scan mostly share a voxel).
  size_t capacity = 16;
  while (capacity < 2 * points.size()) capacity <<= 1;
  struct Slot {
    std::uint64_t key;
    int voxel;
  };
  const std::uint64_t kEmpty = std::numeric_limits<std::uint64_t>::max();
  std::vector<Slot> table(capacity, Slot{kEmpty, -1});
  const size_t mask = capacity - 1;
  int shift = 64;
  for (size_t c = capacity; c > 1; c >>= 1) --shift;  // keep the top log2(capacity) bits

  std::vector<Eigen::Vector3d> sums;
  sums.reserve(points.size() / 4 + 16);
  out->counts.reserve(points.size() / 4 + 16);
  const float inv_leaf_f = static_cast<float>(inv_leaf);
  std::uint64_t last_key = kEmpty;
  int last_voxel = -1;
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3f rel = (points[i] - lo) * inv_leaf_f;
    // Clamp: float rounding can put the maximum one cell past the computed count.
    const auto ix = static_cast<std::uint64_t>(std::min<double>(rel.x(), cells.x()));
    const auto iy = static_cast<std::uint64_t>(std::min<double>(rel.y(), cells.y()));
    const auto iz = static_cast<std::uint64_t>(std::min<double>(rel.z(), cells.z()));
    const std::uint64_t key = (ix << (2 * kBits)) | (iy << kBits) | iz;
    int v = last_voxel;
    if (key != last_key) {
      size_t h = static_cast<size_t>((key * 0x9E3779B97F4A7C15ull) >> shift) & mask;
      while (table[h].key != kEmpty && table[h].key != key) h = (h + 1) & mask;
      if (table[h].key == kEmpty) {
        table[h] = Slot{key, static_cast<int>(sums.size())};
        sums.emplace_back(Eigen::Vector3d::Zero());
        out->counts.push_back(0);
      }
      v = table[h].voxel;
      last_key = key;
      last_voxel = v;
    }
    sums[v] += points[i].cast<double>();
    ++out->counts[v];
    out->voxel_of_point[i] = v;
  }
  out->centroids.resize(sums.size());
  for (size_t v = 0; v < sums.size(); ++v) {
    out->centroids[v] = (sums[v] / out->counts[v]).cast<float>();
  }
}

}  // namespace fg::perception::internal
