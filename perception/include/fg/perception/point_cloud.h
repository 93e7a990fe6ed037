#pragma once
/// @file
/// The point cloud value type of fg::perception (no PCL in sight: PCL stays inside the
/// module's sources), its loaders for PCD and PLY files, and the sensor-to-world transform.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "fg/models/kinematic_model.h"

namespace fg::perception {

/// A point cloud in one frame (usually the sensor frame S). Organized clouds (height > 1) keep
/// the image layout row by row, `points[v * width + u]`, and mark pixels without a return by
/// NaN coordinates; unorganized clouds have height 1. A copyable value type.
struct PointCloud {
  int width = 0;                        ///< points per row; the number of points if unorganized
  int height = 0;                       ///< rows; 1 if unorganized (0 only for an empty cloud)
  std::vector<Eigen::Vector3f> points;  ///< [m]; NaN (or ±∞) marks an invalid point
  /// RGB per point, 0..255; empty if the cloud has no colour, else one per point.
  std::vector<std::array<std::uint8_t, 3>> colors;

  bool organized() const { return height > 1; }
  bool has_colors() const { return !colors.empty(); }
  int size() const { return static_cast<int>(points.size()); }
  bool empty() const { return points.empty(); }

  /// An unorganized cloud (height 1) of these points.
  static PointCloud Unorganized(std::vector<Eigen::Vector3f> points);

  /// Whether the layout is consistent: width, height ≥ 0, width · height = points.size(),
  /// height ≤ 1 if width is 0, and colors empty or one per point. Says why not in `why`.
  bool IsValid(std::string* why) const;
};

/// Reads a PCD file (any PCL data encoding: ascii, binary, binary_compressed), with fields
/// x y z (float32 or float64) and optionally rgb or rgba (packed 4 bytes), organized or not.
/// @throws InputError naming the file for a missing or unreadable file, a corrupt one, or one
///         without x, y and z fields.
PointCloud LoadPcd(const std::string& path);

/// Reads a PLY file (ascii or binary) whose vertex element has x y z and optionally
/// red green blue (and alpha). Organized if the file says so (PCL's camera element, as
/// SavePly writes it), else unorganized.
/// @throws InputError as LoadPcd.
PointCloud LoadPly(const std::string& path);

/// LoadPcd or LoadPly by the file's extension (.pcd or .ply, any case).
/// @throws InputError for another extension, or as the loaders.
PointCloud LoadPointCloud(const std::string& path);

enum class PcdEncoding { kAscii, kBinary, kBinaryCompressed };

/// Writes `cloud` as a PCD file with fields x y z (and rgb if it has colours), keeping its
/// width and height.
/// @throws InputError for an invalid cloud or a file that cannot be written.
void SavePcd(const std::string& path, const PointCloud& cloud,
             PcdEncoding encoding = PcdEncoding::kBinary);

/// Writes `cloud` as a PLY file (binary little-endian unless `ascii`), with colours if any.
/// @throws InputError for an invalid cloud or a file that cannot be written.
void SavePly(const std::string& path, const PointCloud& cloud, bool ascii = false);

/// SavePcd (binary) or SavePly (binary) by the file's extension (.pcd or .ply, any case): the
/// files LoadPointCloud reads back.
/// @throws InputError for another extension, or as the writers.
void SavePointCloud(const std::string& path, const PointCloud& cloud);

/// The cloud with every point mapped from frame S into frame W: p_W = X_WS · p_S. Invalid
/// points stay invalid; layout and colours are kept.
/// @throws InputError for an invalid cloud or a non-finite transform.
PointCloud TransformCloud(const PointCloud& cloud_S, const Eigen::Isometry3d& X_WS);

/// The pose from x, y, z [m] and URDF's fixed-axis roll, pitch, yaw [rad] (fg::models').
using models::PoseFromXyzRpy;

/// Number of points with three finite coordinates.
int CountFinite(const PointCloud& cloud);

}  // namespace fg::perception
