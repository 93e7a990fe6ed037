#pragma once
/// @file
/// Task-map acquisition by sampling (paper §II-A): a random point inside the object's volume,
/// a random hand orientation, the hand placed there, retracted along its approach axis until
/// it no longer penetrates (palm contact), then the coupled finger DoF closed until the finger
/// segments touch. Contacts (points, normals, penetration) come from the collision model and
/// are scored by force closure. Invalid samples are discarded and counted by reason.
/// Sampling runs on all cores and is reproducible for a seed: attempt i draws from its own
/// generator, and the first N valid attempts by index are kept.

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "fg/models/kinematic_model.h"
#include "fg/models/kinematics.h"
#include "fg/models/scenario.h"
#include "fg/planning/grasp_quality.h"

namespace fg::planning {

/// A hand taken from a robot URDF: the subtree below `root_link`, floating.
struct HandSpec {
  std::string name = "humanoid_right_hand";
  std::string urdf;               ///< e.g. models::ModelPath("humanoid")
  std::string root_link = "r_hand";
  std::string palm_link = "r_palm";  ///< +z is the approach axis
  std::string finger_dof = "r_index_proximal_joint";
  std::string palm_body = "r_hand";  ///< the body that makes palm contact
  /// The grasp centre in the palm frame, where the closed hand holds a bar (the point of the
  /// scenario's hand task): 3.5 cm ahead of the humanoid's palm, 4 cm ahead of the arm7's.
  Eigen::Vector3d grasp_point_H = Eigen::Vector3d(0.0, 0.0, 0.035);
};

/// A fingerprint of the hand as the sampler models it: the joints, limits and collision shapes
/// (a mesh's vertices too) of the bodies under `root_link`, and the palm, finger and grasp
/// centre `hand` names. The same for the same hand whichever file holds it, and whatever the
/// rest of that file holds; another for a hand changed in any of these. A stored task map
/// records it (TaskMapBuildOptions::hand_digest) and is rebuilt for another hand of its name.
/// Kept per file (its path and bytes) once computed, while the mesh files its shapes came from
/// keep their size and modification time. Thread-safe.
/// @returns a value < 2⁶³. @throws InputError as models::AddUrdf for a hand that does not load.
std::uint64_t HandDigest(const HandSpec& hand);

/// The paper's humanoid hand (right).
HandSpec HumanoidRightHand();
/// The arm7's three-finger hand (models/urdf/arm7.urdf: palm "palm", master finger DoF
/// finger_1_proximal_joint).
HandSpec Arm7Hand();
/// The hand a scenario grasps with (models::Scenario::grasp_hand), its grasp centre the point
/// of the scenario's hand-position task.
/// @throws InputError if the scenario names no hand.
HandSpec ScenarioHandSpec(const models::Scenario& scenario);

struct GraspSamplerOptions {
  int num_samples = 1000;            ///< valid grasps wanted, ≥ 1
  int max_attempts = 100000;         ///< ≥ num_samples
  unsigned seed = 1;
  int threads = 0;                   ///< 0: every core
  /// Object bodies whose volume the hand starts in (e.g. the basket's handle bars); empty: all.
  std::vector<std::string> sample_bodies;
  double contact_tolerance_m = 0.002;  ///< a segment this close (or closer) touches, > 0
  double max_penetration_m = 0.002;    ///< deeper contact rejects the sample, > 0
  double retract_step_m = 0.002;       ///< > 0
  double max_retract_m = 0.15;         ///< > 0
  double finger_step_rad = 0.02;       ///< > 0
  /// Each finger closes until it touches (an underactuated, compliant coupling, as real
  /// coupled hands have); false: the rigid coupling stops every finger at the first contact.
  bool adaptive_fingers = true;
  GraspQualityOptions quality;
  bool IsValid(std::string* why) const;
};

/// One valid grasp, in the object frame O (the object's root body).
struct GraspSample {
  int attempt = -1;                     ///< index of the attempt that produced it
  Eigen::Isometry3d X_OP = Eigen::Isometry3d::Identity();  ///< palm frame in O
  double finger = 0.0;                  ///< coupled finger DoF at contact [rad]
  std::vector<GraspContact> contacts;   ///< palm and finger segments touching
  std::vector<std::string> contact_bodies;
  GraspQuality quality;
};

struct GraspSamplingResult {
  std::vector<GraspSample> samples;     ///< ordered by attempt
  int attempts = 0;                     ///< attempts made
  std::map<std::string, int> rejected;  ///< reason → count
  double time_ms = 0.0;
  bool cancelled = false;
};

/// The grasp the hand makes from a given palm pose, by the sampler's model: moved along its
/// approach axis until the palm or a finger touches (forward if apart, back if penetrating),
/// the palm touching, the fingers closed, the contacts scored. Used to check what a planned
/// final posture actually grasps. Thread-safe (each call has its own state).
class GraspEvaluator {
 public:
  /// A rigid part of the object: its collision shapes in the object frame O. Each touches the
  /// hand on its own (one contact per hand segment and part, as in sampling a multi-body
  /// object such as the basket and its handle bars).
  struct Part {
    std::string name;
    std::vector<models::Shape> shapes;
  };
  /// The parts of the object rooted at body `object` of a model: that body and every body
  /// below it, each with its shapes in the object's frame, at the configuration of `state`.
  static std::vector<Part> ObjectParts(const models::KinematicState& state, int object);
  /// @throws InputError for invalid options or no shape.
  GraspEvaluator(const HandSpec& hand, const std::vector<Part>& parts,
                 const GraspSamplerOptions& options = {});
  ~GraspEvaluator();
  GraspEvaluator(const GraspEvaluator&) = delete;
  GraspEvaluator& operator=(const GraspEvaluator&) = delete;

  /// From the palm frame X_OP (in O): an empty string and *out for a grasp, else why none is
  /// made (e.g. "no palm contact", "no finger contact"). out->X_OP is where the palm ended.
  /// @throws InputError for a non-finite pose.
  std::string Evaluate(const Eigen::Isometry3d& X_OP, GraspSample* out) const;
  /// As Evaluate, without scoring: the same contacts (and palm pose, finger angle), out->quality
  /// left default. The wrench hull is most of an evaluation's time; this is for callers that
  /// only ask whether, and where, the hand touches.
  std::string Contacts(const Eigen::Isometry3d& X_OP, GraspSample* out) const;

 private:
  std::string Close(const Eigen::Isometry3d& X_OP, GraspSample* out, bool score) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Samples grasps of an object given by its collision shapes in its own frame — e.g. the volume
/// estimate of a perceived object (perception's ToShape(primitive), or its hull mesh) — with
/// the hand starting inside them. `name` names the object body in messages.
/// @throws InputError for invalid options or no shape with a volume.
GraspSamplingResult SampleGrasps(const HandSpec& hand, const std::vector<models::Shape>& object_shapes,
                                 const std::string& name, const GraspSamplerOptions& options,
                                 const std::function<void(int, int)>& progress = nullptr,
                                 const std::function<bool()>& cancel = nullptr);

/// Samples grasps of the object described by `object_urdf` (its root at the origin).
/// `progress(valid, wanted)` is called now and then; `cancel()` stops early (best so far).
/// @throws InputError for invalid options, a bad URDF, or sample bodies the object lacks.
GraspSamplingResult SampleGrasps(const HandSpec& hand, const std::string& object_urdf,
                                 const GraspSamplerOptions& options,
                                 const std::function<void(int, int)>& progress = nullptr,
                                 const std::function<bool()>& cancel = nullptr);

}  // namespace fg::planning
