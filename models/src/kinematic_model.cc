#include "fg/models/kinematic_model.h"

#include <cmath>
#include <limits>
#include <utility>

#include "fg/models/error.h"

namespace fg::models {

Body MakeFixedBody(std::string name, int parent, const Eigen::Isometry3d& X_PB, std::vector<Shape> collision) {
  Body b;
  b.joint_name = name + "_joint";
  b.name = std::move(name);
  b.parent = parent;
  b.joint_type = JointType::kFixed;
  b.X_PJ = X_PB;
  b.collision = std::move(collision);
  return b;
}

Eigen::Isometry3d PoseFromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  X.translation() = xyz;
  return X;
}

const char* ToString(JointType type) {
  switch (type) {
    case JointType::kFixed: return "fixed";
    case JointType::kRevolute: return "revolute";
    case JointType::kContinuous: return "continuous";
    case JointType::kPrismatic: return "prismatic";
  }
  return "?";
}

const char* ToString(ShapeType type) {
  switch (type) {
    case ShapeType::kSphere: return "sphere";
    case ShapeType::kBox: return "box";
    case ShapeType::kCapsule: return "capsule";
    case ShapeType::kCylinder: return "cylinder";
    case ShapeType::kMesh: return "mesh";
  }
  return "?";
}

Shape Shape::Sphere(double radius, const Eigen::Isometry3d& X_BS) {
  Shape s;
  s.type = ShapeType::kSphere;
  s.radius = radius;
  s.X_BS = X_BS;
  return s;
}

Shape Shape::Box(const Eigen::Vector3d& size, const Eigen::Isometry3d& X_BS) {
  Shape s;
  s.type = ShapeType::kBox;
  s.box_size = size;
  s.X_BS = X_BS;
  return s;
}

Shape Shape::Capsule(double radius, double length, const Eigen::Isometry3d& X_BS) {
  Shape s;
  s.type = ShapeType::kCapsule;
  s.radius = radius;
  s.length = length;
  s.X_BS = X_BS;
  return s;
}

Shape Shape::Cylinder(double radius, double length, const Eigen::Isometry3d& X_BS) {
  Shape s;
  s.type = ShapeType::kCylinder;
  s.radius = radius;
  s.length = length;
  s.X_BS = X_BS;
  return s;
}

int KinematicModel::FindBody(std::string_view name) const {
  const auto it = body_index_.find(std::string(name));
  return it == body_index_.end() ? -1 : it->second;
}

int KinematicModel::BodyIndex(std::string_view name) const {
  const int index = FindBody(name);
  FG_THROW_UNLESS(index >= 0, "the model has no body named '", name, "'");
  return index;
}

int KinematicModel::FindDof(std::string_view name) const {
  const auto it = dof_index_.find(std::string(name));
  return it == dof_index_.end() ? -1 : it->second;
}

int KinematicModel::DofIndex(std::string_view name) const {
  const int index = FindDof(name);
  FG_THROW_UNLESS(index >= 0, "the model has no degree of freedom named '", name, "'");
  return index;
}

Eigen::VectorXd KinematicModel::NeutralConfiguration() const {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(num_dofs());
  return q.cwiseMax(lower_).cwiseMin(upper_);
}

int KinematicModel::num_mimic_joints() const {
  int count = 0;
  for (const Body& b : bodies_) {
    if (b.dof >= 0 && dofs_[b.dof].body != &b - bodies_.data()) ++count;
  }
  return count;
}

int KinematicModel::num_shapes() const {
  int count = 0;
  for (const Body& b : bodies_) count += static_cast<int>(b.collision.size());
  return count;
}

KinematicModel KinematicModel::WithFixedJointPose(std::string_view body,
                                                  const Eigen::Isometry3d& X_PJ) const {
  KinematicModel copy = *this;
  Body& b = copy.bodies_[BodyIndex(body)];
  FG_THROW_UNLESS(b.joint_type == JointType::kFixed, "cannot set the pose of body '", body,
                  "': its joint '", b.joint_name, "' is ", ToString(b.joint_type), ", not fixed");
  b.X_PJ = X_PJ;
  return copy;
}

void KinematicModel::Finalize() {
  const double inf = std::numeric_limits<double>::infinity();
  lower_.resize(num_dofs());
  upper_.resize(num_dofs());
  for (int i = 0; i < num_dofs(); ++i) {
    lower_[i] = dofs_[i].limited ? dofs_[i].lower : -inf;
    upper_[i] = dofs_[i].limited ? dofs_[i].upper : inf;
  }
  total_mass_ = 0.0;
  for (Body& b : bodies_) {
    total_mass_ += b.mass;
    b.support.clear();
    if (b.parent >= 0) b.support = bodies_[b.parent].support;
    if (b.dof >= 0) b.support.push_back(static_cast<int>(&b - bodies_.data()));
  }
  com_mass_.clear();
  for (const Body& b : bodies_) com_mass_.push_back(b.support.empty() ? 0.0 : b.mass);
}

ModelBuilder::ModelBuilder() {
  Body world;
  world.name = "world";
  model_.bodies_.push_back(world);
  model_.body_index_["world"] = 0;
}

int ModelBuilder::FindBody(std::string_view name) const { return model_.FindBody(name); }
int ModelBuilder::FindDof(std::string_view name) const { return model_.FindDof(name); }

int ModelBuilder::AddBody(Body body, const Dof& dof) {
  FG_THROW_UNLESS(!body.name.empty(), "a body needs a name");
  FG_THROW_UNLESS(model_.FindBody(body.name) < 0, "duplicate body name '", body.name, "'");
  FG_THROW_UNLESS(body.parent >= 0 && body.parent < model_.num_bodies(), "body '", body.name,
                  "' has no valid parent (index ", body.parent, ")");
  FG_THROW_UNLESS(body.mass >= 0.0 && std::isfinite(body.mass), "body '", body.name,
                  "' has an invalid mass ", body.mass);
  const int index = model_.num_bodies();
  if (body.joint_type == JointType::kFixed) {
    body.dof = -1;
  } else {
    const double n = body.axis_J.norm();
    FG_THROW_UNLESS(n > 1e-12 && std::isfinite(n), "joint '", body.joint_name,
                    "' has a zero or invalid axis");
    body.axis_J /= n;
    if (body.dof == kDeferredDof) {
      // bound later by BindMimic()
    } else if (body.dof < 0) {
      Dof d = dof;
      if (d.name.empty()) d.name = body.joint_name;
      FG_THROW_UNLESS(model_.FindDof(d.name) < 0, "duplicate joint name '", d.name, "'");
      if (body.joint_type == JointType::kContinuous) d.limited = false;
      FG_THROW_UNLESS(!d.limited || d.lower <= d.upper, "joint '", d.name, "' has lower limit ",
                      d.lower, " above its upper limit ", d.upper);
      d.body = index;
      body.dof = model_.num_dofs();
      model_.dof_index_[d.name] = body.dof;
      model_.dofs_.push_back(d);
    } else {
      FG_THROW_UNLESS(body.dof < model_.num_dofs(), "body '", body.name,
                      "' refers to a missing degree of freedom ", body.dof);
    }
  }
  model_.body_index_[body.name] = index;
  model_.bodies_.push_back(std::move(body));
  return index;
}

int ModelBuilder::AddFloatingBase(int parent, const std::string& prefix,
                                  const Eigen::Isometry3d& X_PJ) {
  struct Axis {
    const char* name;
    JointType type;
    Eigen::Vector3d axis;
  };
  const Axis axes[6] = {{"base_x", JointType::kPrismatic, Eigen::Vector3d::UnitX()},
                        {"base_y", JointType::kPrismatic, Eigen::Vector3d::UnitY()},
                        {"base_z", JointType::kPrismatic, Eigen::Vector3d::UnitZ()},
                        {"base_yaw", JointType::kContinuous, Eigen::Vector3d::UnitZ()},
                        {"base_pitch", JointType::kContinuous, Eigen::Vector3d::UnitY()},
                        {"base_roll", JointType::kContinuous, Eigen::Vector3d::UnitX()}};
  int last = parent;
  for (int i = 0; i < 6; ++i) {
    Body b;
    b.name = prefix + axes[i].name;
    b.joint_name = b.name;
    b.parent = last;
    b.joint_type = axes[i].type;
    b.axis_J = axes[i].axis;
    if (i == 0) b.X_PJ = X_PJ;
    Dof d;
    d.name = b.name;
    d.limited = false;
    last = AddBody(b, d);
  }
  return last;
}

void ModelBuilder::BindMimic(int body, int dof, double multiplier, double offset) {
  FG_DEMAND(body > 0 && body < model_.num_bodies());
  FG_DEMAND(dof >= 0 && dof < model_.num_dofs());
  Body& b = model_.bodies_[body];
  FG_THROW_UNLESS(b.joint_type != JointType::kFixed, "joint '", b.joint_name,
                  "' is fixed and cannot mimic another");
  FG_THROW_UNLESS(std::isfinite(multiplier) && std::isfinite(offset), "joint '", b.joint_name,
                  "' has a non-finite mimic multiplier or offset");
  b.dof = dof;
  b.multiplier = multiplier;
  b.offset = offset;
}

void KinematicModel::CheckBound() const {
  for (const Body& b : bodies_) {
    FG_THROW_UNLESS(b.dof != ModelBuilder::kDeferredDof, "joint '", b.joint_name,
                    "' has no coordinate: its mimic was never resolved");
  }
}

KinematicModel ModelBuilder::Build() && {
  model_.CheckBound();
  model_.Finalize();
  return std::move(model_);
}

KinematicModel ModelBuilder::Build() const& {
  KinematicModel copy = model_;
  copy.CheckBound();
  copy.Finalize();
  return copy;
}

}  // namespace fg::models
