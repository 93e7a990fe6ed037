#pragma once
// The simulated robot's execution of a plan, without DDS: the attractor sequence run through
// the planner's own attractor dynamics (A.3–A.5) and whole-body controller (A.2) from the
// robot's current state — once the palm proximity sensor sees the object, to the plan's end
// or until the palm touches — then a final approach along the palm's axis on to palm contact
// (a guarded move), the coupled fingers closed until the segments touch (as the grasp sampler
// does), force closure of the contacts, and a lift. Every collision pair of the scenario is
// checked at every step.

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "fg/models/collision.h"
#include "fg/models/kinematics.h"
#include "fg/models/scenario.h"
#include "fg/planning/attractor.h"
#include "fg/planning/controller.h"
#include "fg/planning/grasp_quality.h"

namespace fg::robot_sim {

/// An execute request in the simulator's terms (the wire's fields, checked by Validate()).
struct ExecuteOrder {
  std::string request_id;
  std::string robot;                     ///< "" = any
  std::vector<std::string> task_layout;  ///< d task components
  int num_attractors = 0;                ///< K
  double dt_s = 0.0;
  double duration_s = 0.0;
  std::vector<double> attractors;        ///< d × K, column-major
  std::vector<std::string> dof_names;    ///< with q_start: the plan's start posture
  std::vector<double> q_start;
  std::string target_object;             ///< "" = every body of the scenario's object
};

struct ExecutorOptions {
  /// The palm proximity sensor fires at this distance of the palm to the object [m], > 0
  /// (the paper's experiment: about 1.5 cm).
  double proximity_m = 0.015;
  /// The sensor is armed from this fraction of the movement on, [0, 1]: the hand may pass close
  /// by the object on its way (the reach is planned around it) without closing. (The reach
  /// stops early only when the palm touches; the sensor's reading is reported.)
  double sensor_armed_from = 0.9;
  /// Final approach along the palm's +z after the attractor sequence, at most this far [m], ≥ 0.
  double max_approach_m = 0.05;
  double approach_speed_m_s = 0.05;  ///< > 0
  /// After palm contact, slide the hand along its finger axis until the contact is at the
  /// palm's centre (a tactile palm), so that fingers and thumb meet around the object. Off by
  /// default: the reach ends where the plan does, at a grasp the planner checked; sliding
  /// moves the hand off it (at the handle's corners onto the other bar).
  bool centre_on_palm = false;
  double finger_speed_rad_s = 2.0;   ///< closing rate of the coupled finger DoF, > 0
  /// A hand segment this close to the object (or closer) is in contact [m], > 0.
  double contact_tolerance_m = 0.002;
  /// Penetration beyond this counts against success, and stops the fingers [m], > 0.
  double max_penetration_m = 0.002;
  double lift_m = 0.10;          ///< hand lifted by this much, world +z [m], ≥ 0
  double lift_duration_s = 1.0;  ///< > 0
  double settle_s = 0.3;         ///< after the approach and the lift, for the dynamics to settle, ≥ 0
  /// A plan's start posture may differ from the robot's by this much per DoF [rad or m], > 0.
  double start_tolerance = 0.05;
  /// Force closure of the contacts. The simulated hand has soft pads: torsional friction
  /// γ = 5 mm (with hard point contacts a palm lying on a bar touches at one point of what is a
  /// line, and a bar caged by palm, fingers and thumb scores no closure).
  planning::GraspQualityOptions quality = SoftPads();
  static planning::GraspQualityOptions SoftPads() {
    planning::GraspQualityOptions q;
    q.torsional_friction_m = 0.005;
    return q;
  }
  bool IsValid(std::string* why) const;
};

/// What happened; the fields of the ExecutionReport.
struct ExecutionOutcome {
  bool success = false;
  std::string message;
  int collisions = 0;             ///< contact events: a pair going from apart to penetrating
  double max_penetration_m = 0.0;
  /// Minimum signed distance over the watched pairs and steps; +∞ if none was measured (a
  /// refused order: reported as −1, "unknown").
  double min_clearance_m = std::numeric_limits<double>::infinity();
  std::string min_clearance_pair;
  bool proximity_fired = false;
  double approach_m = 0.0;        ///< travelled in the final approach [m]
  double centred_m = 0.0;         ///< slide along the palm's finger axis to centre the contact [m]
  double palm_distance_m = 0.0;   ///< palm to the object when the sensor fired (or where it stopped)
  double finger_rad = 0.0;        ///< coupled finger DoF at contact
  int contacts = 0;
  std::vector<std::string> contact_pairs;  ///< "hand body/object body" per contact
  bool force_closure = false;
  double epsilon = 0.0;           ///< Ferrari–Canny ε of the contacts (0 without closure)
  bool grasped = false;           ///< closure and the object lifted with the hand (lift_m > 0)
  double lifted_m = 0.0;
  int steps = 0;
  double execution_time_s = 0.0;  ///< simulated time (steps × dt)
  Eigen::VectorXd final_q;
};

/// Runs orders on one robot in one scene. Not thread-safe (it owns its workspaces).
class Executor {
 public:
  /// @throws InputError for invalid options or a scenario without hand, object or fingers.
  Executor(std::shared_ptr<const models::Scenario> scenario, ExecutorOptions options = {});

  const models::Scenario& scenario() const { return *scenario_; }
  /// The robot's name: the stem of its URDF ("humanoid"), as the service names it.
  const std::string& robot() const { return robot_; }
  std::vector<std::string> dof_names() const;

  /// Why `order` cannot be executed from `q_now` ("" if it can): wrong robot, a task layout
  /// other than the robot's, sizes, non-finite values, an unknown DoF or object, a start
  /// posture far from q_now.
  std::string Validate(const ExecuteOrder& order, const Eigen::VectorXd& q_now) const;

  /// Called after every control step with q_t and q̇_t; return false to abort the execution.
  using StepCallback = std::function<bool(const Eigen::VectorXd& q, const Eigen::VectorXd& qd)>;
  /// Executes a valid order from q_now (Validate() first; an invalid one is reported as a
  /// failure without moving).
  ExecutionOutcome Execute(const ExecuteOrder& order, const Eigen::VectorXd& q_now,
                           const StepCallback& on_step);

 private:
  struct Run;  // one execution's state
  // One control step toward the reference r (A.4, A.2); `finger` if finite sets the coupled
  // finger DoF. Returns false if the callback aborted.
  bool Advance(Run* run, const Eigen::VectorXd& r, double finger = kNoFinger);
  // One control step that moves the coupled finger DoF to `finger` and holds every other joint
  // where it is (the arm holds while the hand closes). Returns false if the callback aborted.
  bool CloseFingers(Run* run, double finger);
  // The watched pairs at the run's state: clearance and contact events.
  void Track(Run* run) const;
  // Moves the hand's position attractor by offset_W (world frame) in a straight line over `ramp`
  // steps, then holds it for settle_s; `done`, checked before each step, ends it early. Returns
  // false if the callback aborted.
  bool MoveHand(Run* run, const Eigen::Vector3d& offset_W, int ramp, double finger,
                const std::function<bool()>& done);
  // Stops the attractor dynamics: the commanded task state is where the robot is, at rest.
  void Rest(Run* run) const;
  // The palm's nearest point to the target bodies at `state`; with `sensor_cone` only those in
  // front of the palm face (what the proximity sensor sees).
  models::PairDistance PalmNearest(const Run& run, const models::KinematicState& state,
                                   bool sensor_cone) const;
  // Palm to the target bodies at `state` as the proximity sensor reads it [m].
  double PalmDistance(const Run& run, const models::KinematicState& state) const;
  // The deepest finger segment (not the palm) against any body of the object at `state` [m].
  double DeepestFinger(const models::KinematicState& state) const;
  static constexpr double kNoFinger = std::numeric_limits<double>::quiet_NaN();

  std::shared_ptr<const models::Scenario> scenario_;
  ExecutorOptions options_;
  std::string robot_;
  planning::WholeBodyController controller_;
  planning::AttractorOptions gains_;  // a, b of (A.4)
  int palm_body_ = -1;                // the body carrying the palm frame (its box is the palm)
  int finger_dof_ = -1;               // the grasping hand's coupled finger DoF
  int position_row_ = -1;             // first row of the hand position in the task
  int position_reference_ = 0;        // the body the hand position is expressed in
  std::vector<int> hand_bodies_;      // palm and finger segments
  // Hand bodies against object bodies (threshold 0): proximity, finger contact, grasp contacts.
  std::unique_ptr<models::CollisionModel> grasp_collision_;
  std::vector<int> grasp_pair_finger_;  // per grasp pair: its finger, −1 for the palm
  int num_fingers_ = 0;
  std::vector<bool> pair_is_grasp_;   // scenario pair i is hand against object
};

}  // namespace fg::robot_sim
