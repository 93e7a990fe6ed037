#pragma once
/// @file
/// Signed distances between pairs of bodies of a KinematicModel, their gradients in joint space,
/// and the proximity penalty the optimizer adds for pairs closer than their threshold.
///
/// CollisionModel is immutable once built (add octrees and pairs first, then share it read-only
/// across threads); every worker owns a CollisionState with its preallocated buffers, like
/// KinematicState. FCL stays inside collision.cc.
///
/// Which routine answers a pair of shapes (PairDistance::method says which did):
///  - exact, in this library, no allocation: spheres, capsules and boxes among each other
///    (segment–segment closest points, segment–box by piecewise-quadratic minimization,
///    box–box by edge–box distances, penetration by the separating-axis test); about
///    0.05 µs capsule–capsule, 0.1 µs capsule–box, 1 µs box–box.
///  - exact, in this library: spheres and capsules against cylinders and closed convex meshes,
///    convex meshes and boxes among each other (separating axes over the mesh's faces and
///    edges, so cost grows with the mesh), and any convex shape against an octree, which is
///    searched cell by cell down the tree. In penetration of an octree the deepest cell
///    decides (DistanceMethod::kEstimate).
///  - a cylinder in contact with a box, cylinder or convex mesh, or a capsule whose segment
///    enters a cylinder: a search from the cylinder's inscribed 64-sided prism, within
///    1.2e-3 of the radii of the truth and never shallower (kEstimate).
///  - FCL 0.7's GJK (known to stop short now and then, so the smaller of both argument orders
///    is taken): a cylinder apart from a box, cylinder or convex mesh (then polished to the
///    closest pair by alternating projections), and anything against a non-convex mesh (its
///    BVH; witness points recomputed on FCL's triangle against spheres and capsules), whose
///    penetration is estimated from FCL's contacts (exactly, as a surface, for spheres and
///    capsules). A shape wholly inside a non-convex mesh is not detected. About 10–20 µs;
///    only the non-convex mesh paths allocate.
/// collision.cc lists the FCL faults found and how each is avoided.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "fg/models/kinematic_model.h"
#include "fg/models/kinematics.h"

namespace octomap {
class OcTree;
}  // namespace octomap

namespace fg::models {

/// Two bodies whose distance is watched: every geometry of body a against every geometry of
/// body b (the shapes in Body::collision, plus any octree attached to the body).
struct CollisionPair {
  int body_a = -1;
  int body_b = -1;
  /// [m] the pair is penalized closer than this (the paper: 0.1 for self and table pairs,
  /// 0.002 for hand and fingers against the basket); finite, ≥ 0.
  double threshold_m = 0.0;
  std::string name;  ///< for messages and logs; MakePairs names it "a/b"
};

/// All pairs (a, b) for a in group_a and b in group_b, in that order, with a ≠ b and each
/// unordered pair once (so MakePairs(m, g, g, θ) gives the self-collision pairs within g).
/// @throws InputError naming a body that is not in `model`, or for a threshold that is
///         negative or not finite.
std::vector<CollisionPair> MakePairs(const KinematicModel& model,
                                     const std::vector<std::string>& group_a,
                                     const std::vector<std::string>& group_b, double threshold_m);

/// Which routine produced a PairDistance (see the file comment).
enum class DistanceMethod {
  kNone,      ///< the pair had no geometry to compare (only empty octrees): distance is +∞
  kAnalytic,  ///< exact, computed by this library
  kFcl,       ///< FCL's distance (apart), or its BVH's nearest triangle recomputed here
  kEstimate,  ///< a penetration estimate: octree cells, non-convex mesh, cylinder prism
};
const char* ToString(DistanceMethod method);

/// The signed distance of one pair at one configuration, with its witness points.
/// The invariant p_A_W − p_B_W = distance_m · n_W holds (up to rounding) for every method.
struct PairDistance {
  int pair = -1;  ///< index into CollisionModel::pairs()
  /// [m] signed distance: positive apart, negative in penetration (minus the depth of the
  /// smallest translation that separates the two). The minimum over the geometry pairs.
  double distance_m = std::numeric_limits<double>::infinity();
  Eigen::Vector3d p_A_W = Eigen::Vector3d::Zero();  ///< witness point on body a, world [m]
  Eigen::Vector3d p_B_W = Eigen::Vector3d::Zero();  ///< witness point on body b, world [m]
  /// Unit normal from B toward A, world: moving A along it increases the distance.
  Eigen::Vector3d n_W = Eigen::Vector3d::UnitZ();
  /// The geometries that attain the minimum, as indices into the body's geometry list:
  /// first its Body::collision shapes in order, then its octrees in the order added.
  int shape_a = -1;
  int shape_b = -1;
  DistanceMethod method = DistanceMethod::kNone;
};

/// The proximity penalty of a pair with threshold θ = threshold_m, as a function of the
/// signed distance d, with κ = penetration_gain:
///   c(d) = 0                  for d ≥ θ
///   c(d) = (θ − d)²           for 0 ≤ d < θ
///   c(d) = (θ − d)² + κ d²    for d < 0   (steeper inside, so penetration is pushed out hard)
/// c is C¹ everywhere: c(θ) = c'(θ) = 0, and at d = 0 both sides give θ² and −2θ. Units: m².
/// @param dc_dd if not null, receives dc/dd [m].
/// @pre threshold_m ≥ 0 and penetration_gain ≥ 0 (FG_DEMAND).
double ProximityPenalty(double distance_m, double threshold_m, double* dc_dd,
                        double penetration_gain = 10.0);

/// An octree obstacle attached to a body, e.g. the perceived scene on the world (body 0).
struct OctreeObstacle {
  std::shared_ptr<const octomap::OcTree> octree;  ///< occupied cells are the obstacle
  int body = 0;
  Eigen::Isometry3d X_BO = Eigen::Isometry3d::Identity();  ///< octree frame O in body frame B
  std::string name = "octree";
};

/// The collision geometry of a KinematicModel and the list of pairs to watch. Copyable; copies
/// share the (immutable) FCL geometry, so a robot model can be copied cheaply and then given a
/// scene octree and the pairs against it.
class CollisionModel {
 public:
  /// Builds the geometry of every shape of every body of `model` (which need not outlive this)
  /// and adds `pairs` (see AddPairs).
  /// @throws InputError for a shape with a non-positive or non-finite size, a mesh without
  ///         triangles or with an index out of range, or a bad pair (see AddPairs).
  explicit CollisionModel(const KinematicModel& model, std::vector<CollisionPair> pairs = {});
  ~CollisionModel();
  CollisionModel(const CollisionModel& other);
  CollisionModel& operator=(const CollisionModel& other);
  CollisionModel(CollisionModel&& other) noexcept;
  CollisionModel& operator=(CollisionModel&& other) noexcept;

  /// Attaches an octree obstacle to `body`; it counts as that body's next geometry. Pairs with
  /// that body, present and future, include it. An octree without occupied cells is allowed
  /// and is never near anything. Not thread-safe: call before sharing the model.
  /// @returns its geometry index within the body.
  /// @throws InputError for a null octree, a body out of range or a non-finite pose.
  int AddOctree(const OctreeObstacle& obstacle);
  int AddOctree(std::shared_ptr<const octomap::OcTree> octree, int body,
                const Eigen::Isometry3d& X_BO = Eigen::Isometry3d::Identity(),
                std::string name = "octree");

  /// Appends pairs. Each is checked: both bodies in range, a ≠ b, both with at least one
  /// geometry (shape or octree, so attach octrees first), threshold finite and ≥ 0.
  /// Not thread-safe: call before sharing the model.
  /// @throws InputError naming the first bad pair; then no pair is added.
  void AddPairs(const std::vector<CollisionPair>& pairs);

  int num_pairs() const;
  const CollisionPair& pair(int index) const;
  const std::vector<CollisionPair>& pairs() const;
  int num_bodies() const;
  int num_dofs() const;
  /// Number of geometries of a body (its shapes, then its octrees).
  int num_geometries(int body) const;
  /// Name of geometry `index` of `body`: the shape's name, or "<body>:<index>" if it has none.
  std::string GeometryName(int body, int index) const;

  /// Signed distance of one pair at the configuration of `kin`, whose model must be the one
  /// this was built from (or a copy of it, e.g. with a fixed joint moved). Thread-safe.
  /// @throws InputError if kin's model has another number of bodies or DoFs, or if `pair` is
  ///         out of range.
  PairDistance ComputeDistance(const KinematicState& kin, int pair) const;
  /// The same, but only where the pair is closer than cutoff_m ≥ 0 (e.g. its penalty
  /// threshold): geometry pairs whose bounding spheres are farther apart are skipped, and a
  /// pair not closer than the cutoff comes back with distance +∞ and method kNone.
  PairDistance ComputeDistance(const KinematicState& kin, int pair, double cutoff_m) const;
  /// All pairs, out->at(i) for pair i. `out` is resized to num_pairs() (no allocation once it
  /// has that size); nothing else allocates except pairs with a non-convex mesh. Thread-safe.
  /// @throws InputError as ComputeDistance.
  void ComputeDistances(const KinematicState& kin, std::vector<PairDistance>* out) const;

 private:
  friend class CollisionState;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Per-thread workspace for the queries of one CollisionModel: the Jacobian buffers of
/// DistanceGradient, sized once. The model must outlive the state.
class CollisionState {
 public:
  explicit CollisionState(const CollisionModel& model);

  const CollisionModel& model() const { return *model_; }

  /// Same as CollisionModel::ComputeDistances.
  void ComputeDistances(const KinematicState& kin, std::vector<PairDistance>* out) const {
    model_->ComputeDistances(kin, out);
  }

  /// Gradient of the signed distance of `pd` (computed at the configuration of `kin`) with
  /// respect to q (1 × num_dofs):  ∂d/∂q = n_Wᵀ (J_A(p_A_W) − J_B(p_B_W)), with J the point
  /// Jacobians of KinematicState. Exact wherever d is differentiable (the witness features do
  /// not switch); zero for a pair at infinite distance. Does not allocate.
  /// @throws InputError if grad has the wrong size, pd.pair is out of range or kin's model
  ///         does not match.
  void DistanceGradient(const KinematicState& kin, const PairDistance& pd,
                        Eigen::Ref<Eigen::RowVectorXd> grad);

 private:
  const CollisionModel* model_;
  Eigen::MatrixXd J_A_;  // 3 × num_dofs
  Eigen::MatrixXd J_B_;  // 3 × num_dofs
};

}  // namespace fg::models
