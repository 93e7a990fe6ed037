#include "fg/planning/grasp_sampler.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <random>
#include <thread>

#include <sys/stat.h>

#include "fg/models/collision.h"
#include "fg/models/error.h"
#include "fg/models/kinematics.h"
#include "fg/models/urdf_loader.h"

namespace fg::planning {
namespace {

constexpr const char* kHandPrefix = "hand/";

struct Volume {
  int body;
  const models::Shape* shape;
  double volume;
};

double ShapeVolume(const models::Shape& s) {
  switch (s.type) {
    case models::ShapeType::kSphere: return 4.0 / 3.0 * M_PI * std::pow(s.radius, 3);
    case models::ShapeType::kBox: return s.box_size.prod();
    case models::ShapeType::kCapsule:
      return M_PI * s.radius * s.radius * s.length + 4.0 / 3.0 * M_PI * std::pow(s.radius, 3);
    case models::ShapeType::kCylinder: return M_PI * s.radius * s.radius * s.length;
    case models::ShapeType::kMesh: return 0.0;  // not sampled inside
  }
  return 0.0;
}

// A point uniformly inside a shape, in its body frame (rejection from the bounding box).
Eigen::Vector3d PointInside(const models::Shape& s, std::mt19937_64* rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (;;) {
    Eigen::Vector3d p(u(*rng), u(*rng), u(*rng));
    switch (s.type) {
      case models::ShapeType::kBox: return s.X_BS * (0.5 * s.box_size.cwiseProduct(p));
      case models::ShapeType::kSphere:
        if (p.squaredNorm() <= 1.0) return s.X_BS * (s.radius * p);
        break;
      case models::ShapeType::kCylinder:
        if (p.head<2>().squaredNorm() <= 1.0) {
          return s.X_BS * Eigen::Vector3d(s.radius * p.x(), s.radius * p.y(), 0.5 * s.length * p.z());
        }
        break;
      case models::ShapeType::kCapsule: {
        const double half = 0.5 * s.length + s.radius;
        const Eigen::Vector3d q(s.radius * p.x(), s.radius * p.y(), half * p.z());
        const double z = std::clamp(q.z(), -0.5 * s.length, 0.5 * s.length);
        if ((q - Eigen::Vector3d(0, 0, z)).norm() <= s.radius) return s.X_BS * q;
        break;
      }
      case models::ShapeType::kMesh: return s.X_BS.translation();
    }
  }
}

Eigen::Quaterniond RandomRotation(std::mt19937_64* rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(*rng), n(*rng), n(*rng), n(*rng));
  return q.normalized();
}

// Floating-base coordinates (x y z yaw pitch roll) of a root pose.
void SetBase(const Eigen::Isometry3d& X_WR, int base, Eigen::VectorXd* q) {
  const Eigen::Matrix3d& R = X_WR.linear();
  (*q).segment<3>(base) = X_WR.translation();
  (*q)[base + 3] = std::atan2(R(1, 0), R(0, 0));
  (*q)[base + 4] = std::atan2(-R(2, 0), std::hypot(R(2, 1), R(2, 2)));
  (*q)[base + 5] = std::atan2(R(2, 1), R(2, 2));
}

struct Scene {
  models::KinematicModel model;
  std::unique_ptr<models::CollisionModel> collision;
  int base_dof = 0, finger_dof = -1, palm = -1, palm_body = -1, object = -1;
  double finger_upper = 0.0;
  /// Per collision pair: the finger its hand body belongs to (the topmost body the coupled
  /// finger DoF moves on its path), −1 for the palm and other bodies the fingers do not move.
  std::vector<int> pair_finger;
  int num_fingers = 0;
  /// Per finger: a bound on how fast any point of it moves per radian of the coupled DoF [m]
  /// (2 R Σ|multiplier| over its joints, R the farthest point from its root joint), so a
  /// signed distance changes by at most this much per radian.
  std::vector<double> finger_speed_bound;
  Eigen::Isometry3d X_PR = Eigen::Isometry3d::Identity();  // hand root in palm frame
  std::vector<Volume> volumes;
  double total_volume = 0.0;
};

// `add_object` puts the object's bodies into the builder, its root at the origin.
Scene MakeScene(const HandSpec& hand, const std::string& object_urdf, const GraspSamplerOptions& o,
                const std::function<void(models::ModelBuilder*)>& add_object) {
  Scene scene;
  models::ModelBuilder builder;
  add_object(&builder);
  const int num_object_bodies = builder.num_bodies();
  models::UrdfOptions hand_options;
  hand_options.floating_base = true;
  hand_options.root_link = hand.root_link;
  hand_options.prefix = kHandPrefix;
  models::AddUrdf(hand.urdf, hand_options, &builder);
  scene.model = std::move(builder).Build();
  const models::KinematicModel& m = scene.model;
  scene.object = 1;
  scene.base_dof = m.DofIndex(std::string(kHandPrefix) + "base_x");
  scene.finger_dof = m.DofIndex(kHandPrefix + hand.finger_dof);
  scene.finger_upper = m.dof(scene.finger_dof).upper;
  scene.palm = m.BodyIndex(kHandPrefix + hand.palm_link);
  scene.palm_body = m.BodyIndex(kHandPrefix + hand.palm_body);
  // Every hand body with shapes against every object body with shapes.
  std::vector<models::CollisionPair> pairs;
  for (int a = num_object_bodies; a < m.num_bodies(); ++a) {
    if (m.body(a).collision.empty()) continue;
    for (int b = 1; b < num_object_bodies; ++b) {
      if (m.body(b).collision.empty()) continue;
      pairs.push_back({a, b, 0.0, m.body(a).name + "/" + m.body(b).name});
    }
  }
  FG_THROW_UNLESS(!pairs.empty(), object_urdf, ": the object or the hand has no collision geometry");
  scene.collision = std::make_unique<models::CollisionModel>(m, pairs);
  std::map<int, int> finger_of_root;
  for (const models::CollisionPair& pair : pairs) {
    int root = -1;
    for (int b = pair.body_a; b > 0 && m.body(b).dof == scene.finger_dof; b = m.body(b).parent) root = b;
    if (root >= 0 && !finger_of_root.count(root)) {
      const int next = static_cast<int>(finger_of_root.size());
      finger_of_root[root] = next;
    }
    scene.pair_finger.push_back(root >= 0 ? finger_of_root[root] : -1);
  }
  scene.num_fingers = static_cast<int>(finger_of_root.size());
  {
    models::KinematicState at_zero(m);
    at_zero.Update(Eigen::VectorXd::Zero(m.num_dofs()));
    auto extent = [](const models::Shape& s) {
      switch (s.type) {
        case models::ShapeType::kSphere: return s.radius;
        case models::ShapeType::kCapsule: return s.radius + 0.5 * s.length;
        case models::ShapeType::kCylinder: return std::hypot(s.radius, 0.5 * s.length);
        case models::ShapeType::kBox: return 0.5 * s.box_size.norm();
        case models::ShapeType::kMesh: {
          double r = 0.0;
          if (s.mesh) {
            for (const Eigen::Vector3d& v : s.mesh->vertices) r = std::max(r, v.norm());
          }
          return r;
        }
      }
      return 0.0;
    };
    scene.finger_speed_bound.assign(static_cast<size_t>(scene.num_fingers), 0.0);
    for (const auto& [root, f] : finger_of_root) {
      const Eigen::Vector3d o = at_zero.X_WB(root).translation();
      double reach = 0.0, multipliers = 0.0;
      for (int b = 1; b < m.num_bodies(); ++b) {
        int top = -1;
        for (int c = b; c > 0 && m.body(c).dof == scene.finger_dof; c = m.body(c).parent) top = c;
        if (top != root) continue;
        multipliers += std::abs(m.body(b).multiplier);
        for (const models::Shape& s : m.body(b).collision) {
          reach = std::max(reach, (at_zero.X_WB(b) * s.X_BS.translation() - o).norm() + extent(s));
        }
      }
      scene.finger_speed_bound[static_cast<size_t>(f)] = 2.0 * reach * multipliers;
    }
  }
  models::KinematicState state(m);
  state.Update(Eigen::VectorXd::Zero(m.num_dofs()));
  scene.X_PR = state.X_WB(scene.palm).inverse() * state.X_WB(m.BodyIndex(kHandPrefix + hand.root_link));
  for (int b = 1; b < num_object_bodies; ++b) {
    const bool wanted = o.sample_bodies.empty() ||
                        std::find(o.sample_bodies.begin(), o.sample_bodies.end(), m.body(b).name) !=
                            o.sample_bodies.end();
    if (!wanted) continue;
    for (const models::Shape& s : m.body(b).collision) {
      const double v = ShapeVolume(s);
      if (v > 0.0) scene.volumes.push_back({b, &s, v});
      scene.total_volume += v;
    }
  }
  for (const std::string& name : o.sample_bodies) {
    const int b = m.FindBody(name);
    FG_THROW_UNLESS(b > 0 && b < num_object_bodies, object_urdf, ": no object body named '", name, "' to sample in");
  }
  FG_THROW_UNLESS(scene.total_volume > 0.0, object_urdf, ": the sampled bodies have no volume");
  return scene;
}

std::string CloseAt(const Scene& scene, const GraspSamplerOptions& o, const Eigen::Isometry3d& X_WP,
                    models::KinematicState* state, std::vector<models::PairDistance>* distances,
                    GraspSample* out, bool bisect_stops = false, bool score = true);

// [m] A signed distance this far below zero still counts as touching, not penetrating. A palm
// pose the sampler returns can touch the object exactly (distance 0 to rounding); checked again
// with the object's shapes moved to another frame (1e-17 m apart), rounding alone must not
// decide whether the hand retracts another step. Far below any physical penetration.
constexpr double kTouchSlack_m = 1e-9;
// Bisections of a finger's stop within a closing step for the grasp check (0.02 rad / 2¹²:
// 5e-6 rad, a micrometre at the fingertip).
constexpr int kStopBisections = 12;

// One attempt; returns an empty reason and fills *out for a valid grasp.
std::string Attempt(const Scene& scene, const GraspSamplerOptions& o, int attempt,
                    models::KinematicState* state, std::vector<models::PairDistance>* distances,
                    GraspSample* out) {
  std::mt19937_64 rng(o.seed * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(attempt) * 0xBF58476D1CE4E5B9ull + 1);
  const models::KinematicModel& m = scene.model;
  // A point inside the volume, a random orientation.
  std::uniform_real_distribution<double> u(0.0, scene.total_volume);
  double pick = u(rng);
  const Volume* volume = &scene.volumes.back();
  for (const Volume& v : scene.volumes) {
    if (pick < v.volume) {
      volume = &v;
      break;
    }
    pick -= v.volume;
  }
  state->Update(Eigen::VectorXd::Zero(m.num_dofs()));
  const Eigen::Vector3d p_W = state->X_WB(volume->body) * PointInside(*volume->shape, &rng);
  Eigen::Isometry3d X_WP = Eigen::Isometry3d::Identity();
  X_WP.linear() = RandomRotation(&rng).toRotationMatrix();
  X_WP.translation() = p_W;
  const std::string reason = CloseAt(scene, o, X_WP, state, distances, out);
  out->attempt = attempt;
  return reason;
}

// The hand at palm pose X_WP (world = object frame, the object at rest): retracted along its
// approach axis until nothing penetrates, which must leave the palm touching; then the fingers
// closed. Returns an empty reason and fills *out for a grasp.
std::string CloseAt(const Scene& scene, const GraspSamplerOptions& o, const Eigen::Isometry3d& X_WP,
                    models::KinematicState* state, std::vector<models::PairDistance>* distances,
                    GraspSample* out, bool bisect_stops, bool score) {
  const models::KinematicModel& m = scene.model;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(m.num_dofs());
  const Eigen::Vector3d approach = X_WP.linear().col(2);
  auto place = [&](double retract, double finger) {
    Eigen::Isometry3d X = X_WP;
    X.translation() -= retract * approach;
    SetBase(X * scene.X_PR, scene.base_dof, &q);
    q[scene.finger_dof] = finger;
    state->Update(q);
    scene.collision->ComputeDistances(*state, distances);
  };
  auto deepest = [&](bool fingers_only) {
    double d = std::numeric_limits<double>::infinity();
    for (const auto& pd : *distances) {
      const int a = scene.collision->pair(pd.pair).body_a;
      if (fingers_only && a == scene.palm_body) continue;
      d = std::min(d, pd.distance_m);
    }
    return d;
  };
  // Retract along the approach axis until nothing penetrates. A translation by s changes every
  // signed distance by at most s, so with the deepest penetration p no retraction shorter than
  // p can be free: the retraction jumps by p (rounded up to whole steps), never past a free one.
  double retract = 0.0;
  for (place(retract, 0.0);;) {
    const double d = deepest(false);
    if (d >= -kTouchSlack_m) break;
    retract += o.retract_step_m * std::max(1.0, std::floor(-d / o.retract_step_m));
    if (retract > o.max_retract_m) return "no way out along the approach axis";
    place(retract, 0.0);
  }
  // Palm contact: the palm is what touches.
  double palm_distance = std::numeric_limits<double>::infinity();
  for (const auto& pd : *distances) {
    if (scene.collision->pair(pd.pair).body_a == scene.palm_body) {
      palm_distance = std::min(palm_distance, pd.distance_m);
    }
  }
  if (palm_distance > o.retract_step_m + o.contact_tolerance_m) return "no palm contact";
  // Close the fingers. Rigidly coupled: all stop when a segment would penetrate. Adaptive
  // (an underactuated, compliant coupling): each finger closes on until it touches, so every
  // finger's contacts are those at its own closing angle (the fingers are separate chains
  // from the palm: one finger's geometry does not depend on another's angle).
  const Eigen::Isometry3d X_OW = state->X_WB(scene.object).inverse();
  out->contacts.clear();
  out->contact_bodies.clear();
  bool finger_contact = false;
  auto add_contact = [&](const models::PairDistance& pd, double tolerance) {
    if (pd.distance_m > tolerance) return false;
    const int a = scene.collision->pair(pd.pair).body_a;
    GraspContact c;
    c.p_OC = X_OW * pd.p_B_W;
    c.n_O = -(X_OW.linear() * pd.n_W).normalized();  // n points from the object to the hand
    c.penetration_m = std::max(0.0, -pd.distance_m);
    out->contacts.push_back(c);
    out->contact_bodies.push_back(m.body(a).name.substr(std::string(kHandPrefix).size()));
    return true;
  };
  // The palm (and whatever the fingers do not move): brought into contact to within one
  // retraction step.
  for (const auto& pd : *distances) {
    if (scene.pair_finger[static_cast<size_t>(pd.pair)] < 0) add_contact(pd, o.contact_tolerance_m + o.retract_step_m);
  }
  const int groups = o.adaptive_fingers ? scene.num_fingers : std::min(1, scene.num_fingers);
  auto group_of = [&](int pair) {
    const int f = scene.pair_finger[static_cast<size_t>(pair)];
    return f < 0 ? -1 : (o.adaptive_fingers ? f : 0);
  };
  std::vector<bool> closing(static_cast<size_t>(groups), true);
  // The fingers at `angle`: the distances of group `only`'s pairs computed again (−1: every
  // closing group's). The others' stay: their bodies did not move (the palm's), or their finger
  // has stopped and its distances are not read again.
  std::vector<std::vector<int>> pairs_of(static_cast<size_t>(groups));
  for (int i = 0; i < scene.collision->num_pairs(); ++i) {
    if (group_of(i) >= 0) pairs_of[static_cast<size_t>(group_of(i))].push_back(i);
  }
  auto close_to = [&](double angle, int only) {
    q[scene.finger_dof] = angle;
    state->Update(q);
    for (int g = 0; g < groups; ++g) {
      if (only >= 0 ? g != only : !closing[static_cast<size_t>(g)]) continue;
      for (const int i : pairs_of[static_cast<size_t>(g)]) {
        (*distances)[static_cast<size_t>(i)] = scene.collision->ComputeDistance(*state, i);
      }
    }
  };
  std::vector<models::PairDistance> previous = *distances;
  double finger = 0.0, first_stop = -1.0;
  auto stop = [&](int g, const std::vector<models::PairDistance>& at, double angle) {
    closing[static_cast<size_t>(g)] = false;
    if (first_stop < 0.0) first_stop = angle;
    for (const auto& pd : at) {
      if (group_of(pd.pair) == g) finger_contact |= add_contact(pd, o.contact_tolerance_m);
    }
  };
  while (std::find(closing.begin(), closing.end(), true) != closing.end()) {
    const double next = finger + o.finger_step_rad;
    if (next > scene.finger_upper) {
      for (int g = 0; g < groups; ++g) {
        if (closing[static_cast<size_t>(g)]) stop(g, previous, finger);
      }
      break;
    }
    close_to(next, -1);
    std::vector<double> deepest_of(static_cast<size_t>(groups), std::numeric_limits<double>::infinity());
    for (const auto& pd : *distances) {
      const int g = group_of(pd.pair);
      if (g >= 0) deepest_of[static_cast<size_t>(g)] = std::min(deepest_of[static_cast<size_t>(g)], pd.distance_m);
    }
    for (int g = 0; g < groups; ++g) {
      if (!closing[static_cast<size_t>(g)] || deepest_of[static_cast<size_t>(g)] >= -o.max_penetration_m) continue;
      if (!bisect_stops) {
        stop(g, previous, finger);
        continue;
      }
      // The finger touches within this step: bisected to the largest angle short of the
      // penetration limit, as the executing robot closes (its contacts are those there).
      const std::vector<models::PairDistance> at_next = *distances;
      double lo = finger, hi = next;
      std::vector<models::PairDistance> at_lo = previous;
      for (int i = 0; i < kStopBisections; ++i) {
        const double mid = 0.5 * (lo + hi);
        close_to(mid, g);
        double deepest_g = std::numeric_limits<double>::infinity();
        for (const auto& pd : *distances) {
          if (group_of(pd.pair) == g) deepest_g = std::min(deepest_g, pd.distance_m);
        }
        if (deepest_g < -o.max_penetration_m) {
          hi = mid;
        } else {
          lo = mid;
          at_lo = *distances;
        }
      }
      stop(g, at_lo, lo);
      *distances = at_next;
    }
    previous = *distances;
    finger = next;
    // No closing finger can penetrate beyond the tolerance before its clearance is used up at
    // its speed bound: skip the steps in between (the same stops as stepping through them).
    if (o.adaptive_fingers) {
      double skip = std::numeric_limits<double>::infinity();
      for (int g = 0; g < groups; ++g) {
        if (!closing[static_cast<size_t>(g)]) continue;
        const double bound = scene.finger_speed_bound[static_cast<size_t>(g)];
        skip = bound > 0.0 ? std::min(skip, (deepest_of[static_cast<size_t>(g)] + o.max_penetration_m) / bound) : 0.0;
      }
      const double steps = std::floor(skip / o.finger_step_rad) - 1.0;
      if (steps >= 1.0 && std::isfinite(steps)) {
        const double jumped = std::min(finger + steps * o.finger_step_rad, scene.finger_upper - o.finger_step_rad);
        if (jumped > finger) {
          finger = jumped;
          close_to(finger, -1);
          previous = *distances;
        }
      }
    }
  }
  if (!finger_contact) return "no finger contact";
  q[scene.finger_dof] = 0.0;
  state->Update(q);
  out->X_OP = X_OW * state->X_WB(scene.palm);
  out->finger = first_stop >= 0.0 ? first_stop : finger;
  out->quality = score ? EvaluateGraspQuality(out->contacts, o.quality) : GraspQuality{};
  return "";
}

GraspSamplingResult Sample(const Scene& scene, const GraspSamplerOptions& o,
                           const std::function<void(int, int)>& progress,
                           const std::function<bool()>& cancel,
                           std::chrono::steady_clock::time_point start);

}  // namespace

namespace {

// FNV-1a over the bytes of what is mixed in.
class Digest {
 public:
  void Bytes(const void* data, size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < n; ++i) h_ = (h_ ^ p[i]) * 1099511628211ull;
  }
  void Int(std::int64_t v) { Bytes(&v, sizeof(v)); }
  void Real(double v) { Bytes(&v, sizeof(v)); }
  void Text(const std::string& s) {
    Int(static_cast<std::int64_t>(s.size()));
    Bytes(s.data(), s.size());
  }
  void Vector(const Eigen::Vector3d& v) {
    for (int i = 0; i < 3; ++i) Real(v[i]);
  }
  void Pose(const Eigen::Isometry3d& X) {
    for (int i = 0; i < 12; ++i) Real(X.matrix().data()[i]);
  }
  std::uint64_t value() const { return h_ & 0x7fffffffffffffffull; }

 private:
  std::uint64_t h_ = 1469598103934665603ull;
};

// A file's size and modification time (ns), or −1s for one that cannot be read.
struct FileStamp {
  std::string path;
  std::int64_t size = -1, modified_ns = -1;
  bool operator==(const FileStamp& o) const {
    return path == o.path && size == o.size && modified_ns == o.modified_ns;
  }
};

FileStamp StampOf(const std::string& path) {
  FileStamp stamp;
  stamp.path = path;
  struct stat st;
  if (::stat(path.c_str(), &st) == 0) {
    stamp.size = static_cast<std::int64_t>(st.st_size);
    stamp.modified_ns = static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
  }
  return stamp;
}

// The hand's digest, and the stamps of the mesh files its shapes were read from.
std::uint64_t ComputeHandDigest(const HandSpec& hand, std::vector<FileStamp>* meshes) {
  models::ModelBuilder builder;
  models::UrdfOptions options;
  options.floating_base = true;
  options.root_link = hand.root_link;
  models::AddUrdf(hand.urdf, options, &builder);
  const models::KinematicModel m = std::move(builder).Build();
  Digest d;
  d.Text(hand.root_link);
  d.Text(hand.palm_link);
  d.Text(hand.finger_dof);
  d.Text(hand.palm_body);
  d.Vector(hand.grasp_point_H);
  for (const models::Body& b : m.bodies()) {
    d.Text(b.name);
    d.Int(b.parent);
    d.Int(static_cast<std::int64_t>(b.joint_type));
    d.Pose(b.X_PJ);
    d.Vector(b.axis_J);
    d.Int(b.dof);
    d.Real(b.multiplier);
    d.Real(b.offset);
    d.Int(static_cast<std::int64_t>(b.collision.size()));
    for (const models::Shape& s : b.collision) {
      d.Int(static_cast<std::int64_t>(s.type));
      d.Real(s.radius);
      d.Real(s.length);
      d.Vector(s.box_size);
      d.Pose(s.X_BS);
      if (s.mesh) {
        if (!s.mesh->source.empty()) meshes->push_back(StampOf(s.mesh->source));
        d.Int(static_cast<std::int64_t>(s.mesh->vertices.size()));
        for (const Eigen::Vector3d& v : s.mesh->vertices) d.Vector(v);
        for (const Eigen::Vector3i& t : s.mesh->triangles) {
          for (int i = 0; i < 3; ++i) d.Int(t[i]);
        }
      }
    }
  }
  for (const models::Dof& f : m.dofs()) {
    d.Text(f.name);
    d.Int(f.limited ? 1 : 0);
    d.Real(f.lower);
    d.Real(f.upper);
  }
  return d.value();
}

}  // namespace

std::uint64_t HandDigest(const HandSpec& hand) {
  // Keyed by the file's bytes as they are now (~0.1 ms for the humanoid's 45 kB) and the
  // names; an entry holds while the mesh files the hand's shapes came from keep their size and
  // modification time (a mesh edited in place under its name is read again).
  Digest key;
  key.Text(hand.urdf);
  {
    std::ifstream in(hand.urdf, std::ios::binary);
    char buffer[65536];
    while (in) {
      in.read(buffer, sizeof buffer);
      key.Bytes(buffer, static_cast<size_t>(in.gcount()));
    }
  }
  key.Text(hand.root_link);
  key.Text(hand.palm_link);
  key.Text(hand.finger_dof);
  key.Text(hand.palm_body);
  key.Vector(hand.grasp_point_H);
  struct Known {
    std::uint64_t digest;
    std::vector<FileStamp> meshes;
  };
  static std::mutex mutex;
  static std::map<std::uint64_t, Known> known;
  {
    std::lock_guard<std::mutex> lock(mutex);
    const auto it = known.find(key.value());
    if (it != known.end() &&
        std::all_of(it->second.meshes.begin(), it->second.meshes.end(),
                    [](const FileStamp& m) { return StampOf(m.path) == m; })) {
      return it->second.digest;
    }
  }
  Known k;
  k.digest = ComputeHandDigest(hand, &k.meshes);
  std::lock_guard<std::mutex> lock(mutex);
  if (known.size() >= 256) known.clear();  // (a long-running service meeting many hand files)
  known[key.value()] = k;
  return k.digest;
}

HandSpec HumanoidRightHand() {
  HandSpec hand;
  hand.urdf = models::ModelPath("humanoid");
  return hand;
}

HandSpec Arm7Hand() {
  HandSpec hand;
  hand.name = "arm7_hand";
  hand.urdf = models::ModelPath("arm7");
  hand.root_link = "hand";
  hand.palm_link = "palm";
  hand.finger_dof = "finger_1_proximal_joint";
  hand.palm_body = "hand";
  hand.grasp_point_H = Eigen::Vector3d(0.0, 0.0, 0.04);
  return hand;
}

HandSpec ScenarioHandSpec(const models::Scenario& scenario) {
  const models::ScenarioHand& h = scenario.grasp_hand;
  FG_THROW_UNLESS(!h.name.empty() && !h.urdf.empty(), "scenario ", scenario.name, " names no hand to grasp with");
  HandSpec hand;
  hand.name = h.name;
  hand.urdf = h.urdf;
  hand.root_link = h.root_link;
  hand.palm_link = h.palm_link;
  hand.finger_dof = h.finger_dof;
  hand.palm_body = h.palm_body;
  for (const models::TaskElement& e : scenario.task.elements()) {
    if (e.type == models::TaskType::kPosition && e.effector == scenario.hand && e.reference == scenario.object) {
      hand.grasp_point_H = e.point_E;
      break;
    }
  }
  return hand;
}

bool GraspSamplerOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (num_samples < 1) return fail("num_samples must be ≥ 1");
  if (max_attempts < num_samples) return fail("max_attempts must be ≥ num_samples");
  if (threads < 0) return fail("threads must be ≥ 0");
  for (const auto& [name, v] : {std::pair{"contact_tolerance_m", contact_tolerance_m},
                                {"max_penetration_m", max_penetration_m},
                                {"retract_step_m", retract_step_m},
                                {"max_retract_m", max_retract_m},
                                {"finger_step_rad", finger_step_rad}}) {
    if (!(v > 0.0) || !std::isfinite(v)) return fail(std::string(name) + " must be > 0");
  }
  return quality.IsValid(why);
}

struct GraspEvaluator::Impl {
  Scene scene;
  GraspSamplerOptions options;
};

GraspEvaluator::GraspEvaluator(const HandSpec& hand, const std::vector<Part>& parts,
                               const GraspSamplerOptions& options)
    : impl_(std::make_unique<Impl>()) {
  std::string why;
  FG_THROW_UNLESS(options.IsValid(&why), "invalid grasp sampler options: ", why);
  bool any = false;
  for (const Part& part : parts) any |= !part.shapes.empty();
  FG_THROW_UNLESS(any, "the object to grasp has no shapes");
  impl_->options = options;
  impl_->options.sample_bodies.clear();
  // The object's root (body 1, at the origin) first, then each part fixed to it.
  impl_->scene = MakeScene(hand, parts.front().name, impl_->options, [&](models::ModelBuilder* builder) {
    for (size_t i = 0; i < parts.size(); ++i) {
      models::Body body;
      body.name = parts[i].name;
      body.parent = i == 0 ? 0 : 1;
      body.mass = 1.0;
      body.collision = parts[i].shapes;
      builder->AddBody(body);
    }
  });
}

GraspEvaluator::~GraspEvaluator() = default;

std::vector<GraspEvaluator::Part> GraspEvaluator::ObjectParts(const models::KinematicState& state, int object) {
  const models::KinematicModel& m = state.model();
  FG_THROW_UNLESS(object > 0 && object < m.num_bodies(), "object body ", object, " is outside [1, ",
                  m.num_bodies(), ")");
  const Eigen::Isometry3d X_OW = state.X_WB(object).inverse();
  std::vector<Part> parts;
  for (int b = object; b < m.num_bodies(); ++b) {
    int a = b;
    while (a > 0 && a != object) a = m.body(a).parent;
    if (a != object) continue;
    Part part{m.body(b).name, {}};
    for (models::Shape s : m.body(b).collision) {
      s.X_BS = X_OW * state.X_WB(b) * s.X_BS;
      part.shapes.push_back(std::move(s));
    }
    parts.push_back(std::move(part));
  }
  return parts;
}

std::string GraspEvaluator::Evaluate(const Eigen::Isometry3d& X_OP, GraspSample* out) const {
  return Close(X_OP, out, /*score=*/true);
}

std::string GraspEvaluator::Contacts(const Eigen::Isometry3d& X_OP, GraspSample* out) const {
  return Close(X_OP, out, /*score=*/false);
}

std::string GraspEvaluator::Close(const Eigen::Isometry3d& X_OP, GraspSample* out, bool score) const {
  FG_DEMAND(out != nullptr);
  FG_THROW_UNLESS(X_OP.matrix().allFinite(), "the palm pose to grasp from is not finite");
  const Scene& scene = impl_->scene;
  const GraspSamplerOptions& o = impl_->options;
  models::KinematicState state(scene.model);
  std::vector<models::PairDistance> distances;
  // The open hand at the pose: how far the palm is from the object (its pairs alone).
  Eigen::VectorXd q = Eigen::VectorXd::Zero(scene.model.num_dofs());
  std::vector<int> palm_pairs;
  for (int i = 0; i < scene.collision->num_pairs(); ++i) {
    if (scene.collision->pair(i).body_a == scene.palm_body) palm_pairs.push_back(i);
  }
  auto palm_distance = [&](const Eigen::Isometry3d& X_WP) {
    SetBase(X_WP * scene.X_PR, scene.base_dof, &q);
    state.Update(q);
    double palm = std::numeric_limits<double>::infinity();
    for (const int i : palm_pairs) palm = std::min(palm, scene.collision->ComputeDistance(state, i).distance_m);
    return palm;
  };
  // Apart: moved forward along the approach axis until the palm touches, as a hand approaching
  // under its palm sensor does (a finger in the way then makes the retraction below leave the
  // palm short: no grasp); in contact or penetrating: as sampled. Each move is the palm's
  // distance to the object, never more than the way along the axis: no overshoot.
  Eigen::Isometry3d X_WP = X_OP;  // the object frame is the world here
  const double touch = 0.25 * o.contact_tolerance_m;
  double travelled = 0.0;
  for (int k = 0; k < 100; ++k) {
    const double d = palm_distance(X_WP);
    if (d <= touch) break;
    travelled += d;
    if (travelled > o.max_retract_m) {
      return "the palm does not reach the object within " + std::to_string(o.max_retract_m) +
             " m along its approach axis";
    }
    X_WP.translation() += d * X_WP.linear().col(2);
  }
  out->attempt = -1;
  return CloseAt(scene, o, X_WP, &state, &distances, out, /*bisect_stops=*/true, score);
}

GraspSamplingResult SampleGrasps(const HandSpec& hand, const std::string& object_urdf,
                                 const GraspSamplerOptions& o,
                                 const std::function<void(int, int)>& progress,
                                 const std::function<bool()>& cancel) {
  const auto start = std::chrono::steady_clock::now();
  std::string why;
  FG_THROW_UNLESS(o.IsValid(&why), "invalid grasp sampler options: ", why);
  const Scene scene = MakeScene(hand, object_urdf, o, [&](models::ModelBuilder* builder) {
    models::AddUrdf(object_urdf, models::UrdfOptions{}, builder);
  });
  return Sample(scene, o, progress, cancel, start);
}

GraspSamplingResult SampleGrasps(const HandSpec& hand, const std::vector<models::Shape>& object_shapes,
                                 const std::string& name, const GraspSamplerOptions& o,
                                 const std::function<void(int, int)>& progress,
                                 const std::function<bool()>& cancel) {
  const auto start = std::chrono::steady_clock::now();
  std::string why;
  FG_THROW_UNLESS(o.IsValid(&why), "invalid grasp sampler options: ", why);
  FG_THROW_UNLESS(!object_shapes.empty(), name, ": no shapes to sample grasps of");
  const Scene scene = MakeScene(hand, name, o, [&](models::ModelBuilder* builder) {
    models::Body body;
    body.name = name;
    body.parent = 0;
    body.mass = 1.0;
    body.collision = object_shapes;
    builder->AddBody(body);
  });
  return Sample(scene, o, progress, cancel, start);
}

namespace {

GraspSamplingResult Sample(const Scene& scene, const GraspSamplerOptions& o,
                           const std::function<void(int, int)>& progress,
                           const std::function<bool()>& cancel,
                           std::chrono::steady_clock::time_point start) {
  const int threads = o.threads > 0 ? o.threads : std::max(1u, std::thread::hardware_concurrency());
  std::atomic<int> next{0}, valid{0};
  std::atomic<bool> stop{false};
  std::mutex mutex;
  GraspSamplingResult result;
  std::vector<std::pair<int, std::string>> rejections;  // attempt, reason
  auto work = [&] {
    models::KinematicState state(scene.model);
    std::vector<models::PairDistance> distances;
    std::vector<GraspSample> mine;
    std::vector<std::pair<int, std::string>> rejected;
    while (!stop.load()) {
      const int attempt = next.fetch_add(1);
      if (attempt >= o.max_attempts) break;
      GraspSample sample;
      const std::string reason = Attempt(scene, o, attempt, &state, &distances, &sample);
      if (reason.empty()) {
        mine.push_back(std::move(sample));
        if (valid.fetch_add(1) + 1 >= o.num_samples) stop = true;
      } else {
        rejected.emplace_back(attempt, reason);
      }
      if (cancel && (attempt % 64) == 0 && cancel()) {
        stop = true;
        result.cancelled = true;
      }
      if (progress && (attempt % 64) == 0) {
        std::lock_guard<std::mutex> lock(mutex);
        progress(std::min(valid.load(), o.num_samples), o.num_samples);
      }
    }
    std::lock_guard<std::mutex> lock(mutex);
    for (auto& s : mine) result.samples.push_back(std::move(s));
    for (auto& r : rejected) rejections.push_back(std::move(r));
  };
  std::vector<std::thread> pool;
  for (int i = 0; i < threads; ++i) pool.emplace_back(work);
  for (auto& t : pool) t.join();
  // Keep the first num_samples valid attempts by index: the same set whatever the timing.
  std::sort(result.samples.begin(), result.samples.end(),
            [](const GraspSample& a, const GraspSample& b) { return a.attempt < b.attempt; });
  if (static_cast<int>(result.samples.size()) > o.num_samples) result.samples.resize(o.num_samples);
  // Attempts up to the last kept one (the rest ran past the goal and are not counted).
  result.attempts = result.samples.size() == static_cast<size_t>(o.num_samples)
                        ? result.samples.back().attempt + 1
                        : std::min(next.load(), o.max_attempts);
  // Rejections below that cutoff only, so the counts do not depend on the timing either.
  for (const auto& [attempt, reason] : rejections) {
    if (attempt < result.attempts) ++result.rejected[reason];
  }
  if (progress) progress(static_cast<int>(result.samples.size()), o.num_samples);
  result.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace

}  // namespace fg::planning
