#pragma once
/// @file
/// A simulated depth camera: renders an organized point cloud of the collision shapes of a
/// KinematicModel (every body's shapes at their world poses: box, sphere, cylinder, capsule,
/// mesh) by ray casting, with a Kinect-like noise model. Used by tests, benchmarks and the
/// simulated robot. Needs no PCL.
///
/// Camera frame C is the optical frame: z forward (along the optical axis), x right, y down.
/// Pixel (u, v) sees along (( u − cx) / fx, (v − cy) / fy, 1) in C; the point it returns is
/// that direction times the measured depth z (so points are in C, as from a real sensor).
/// Noise: z_measured = z + N(0, σ²), σ = k z²; a return whose incidence angle θ (between the
/// ray and the surface normal) exceeds grazing_start_rad is dropped with probability rising
/// linearly to 1 at grazing_end_rad; any return is also dropped with dropout_probability.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "fg/models/kinematic_model.h"
#include "fg/models/kinematics.h"
#include "fg/perception/point_cloud.h"

namespace fg::perception {

struct CameraIntrinsics {
  int width = 640;           ///< [px] ≥ 1
  int height = 480;          ///< [px] ≥ 1
  double fx = 525.0;         ///< [px] focal length, > 0 (Kinect v1 depth camera)
  double fy = 525.0;         ///< [px] > 0
  double cx = 319.5;         ///< [px] principal point
  double cy = 239.5;         ///< [px]
  double min_depth_m = 0.4;  ///< [m] nearer returns are invalid; ≥ 0
  double max_depth_m = 5.0;  ///< [m] farther returns are invalid; > min_depth_m
  bool IsValid(std::string* why) const;
};

struct DepthNoiseOptions {
  bool enabled = true;
  /// k of σ = k z² [1/m]: 0.0015 gives 1.5 mm at 1 m, 6 mm at 2 m (Kinect v1 class); ≥ 0.
  double sigma_per_m = 0.0015;
  double grazing_start_rad = 1.2217;  ///< 70°; dropouts start here, [0, π/2]
  double grazing_end_rad = 1.4835;    ///< 85°; all dropped from here, [start, π/2]
  double dropout_probability = 0.0;   ///< independent of angle, [0, 1]
  bool IsValid(std::string* why) const;
};

struct DepthCameraOptions {
  CameraIntrinsics intrinsics;
  DepthNoiseOptions noise;
  std::uint32_t seed = 1;  ///< of the std::mt19937 that Render() uses when given none
  bool IsValid(std::string* why) const;
};

/// Renders the collision shapes of a model. Immutable after construction; Render() is const
/// and thread-safe when each thread passes its own generator.
class DepthCamera {
 public:
  /// Collects the collision shapes of every body of `model` (which need not outlive this).
  /// @throws InputError for invalid options or a shape with a non-positive size.
  explicit DepthCamera(const models::KinematicModel& model, DepthCameraOptions options = {});

  const DepthCameraOptions& options() const { return options_; }
  int num_shapes() const { return static_cast<int>(shapes_.size()); }

  /// An organized width × height cloud in frame C (NaN where a ray hits nothing, is out of
  /// the depth range, or dropped), seen from X_WC with the bodies at the poses of `state`,
  /// whose model must have as many bodies as the one given to the constructor.
  /// Noise is drawn from `rng`.
  /// @throws InputError for a state of another model or a non-finite X_WC.
  PointCloud Render(const models::KinematicState& state, const Eigen::Isometry3d& X_WC,
                    std::mt19937* rng) const;
  /// The same with a generator seeded by options().seed (the same image every call).
  PointCloud Render(const models::KinematicState& state, const Eigen::Isometry3d& X_WC) const;

  /// The exact (noise-free, no dropout) depth z [m] of pixel (u, v), +∞ if nothing is hit.
  double RayDepth(const models::KinematicState& state, const Eigen::Isometry3d& X_WC, double u,
                  double v) const;

 private:
  struct ShapeRef {
    int body = 0;
    models::Shape shape;
    double bounding_radius = 0.0;  // of the shape about its frame's origin [m]
  };
  DepthCameraOptions options_;
  int num_bodies_ = 0;
  std::vector<ShapeRef> shapes_;
};

/// The optical-frame pose of a camera at p_WC looking at p_W_target, with the image's "up"
/// (−y of C) as close to up_W as possible.
/// @throws InputError if the two points coincide or the view direction is parallel to up_W.
Eigen::Isometry3d LookAt(const Eigen::Vector3d& p_WC, const Eigen::Vector3d& p_W_target,
                         const Eigen::Vector3d& up_W = Eigen::Vector3d::UnitZ());

}  // namespace fg::perception
