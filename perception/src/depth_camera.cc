#include "fg/perception/depth_camera.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "fg/models/error.h"

namespace fg::perception {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMinT = 1e-9;  // rays start at the optical centre; hits before it are ignored

struct Hit {
  double t = kInf;  // ray parameter; the depth z, since the ray's direction has z_C = 1
  Eigen::Vector3d n_S = Eigen::Vector3d::UnitZ();  // surface normal in the shape frame
};

void Consider(double t, const Eigen::Vector3d& n_S, Hit* hit) {
  if (t > kMinT && t < hit->t) {
    hit->t = t;
    hit->n_S = n_S;
  }
}

// Both roots of a t² + b t + c = 0 (a > 0), ascending; false if none are real.
bool Roots(double a, double b, double c, double* t0, double* t1) {
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0 || !(a > 0.0)) return false;
  const double s = std::sqrt(disc);
  // Numerically stable form.
  const double q = -0.5 * (b + (b >= 0.0 ? s : -s));
  double r0 = q / a, r1 = q != 0.0 ? c / q : r0;
  if (r0 > r1) std::swap(r0, r1);
  *t0 = r0;
  *t1 = r1;
  return true;
}

void IntersectSphere(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                     const Eigen::Vector3d& center, double r, Hit* hit) {
  const Eigen::Vector3d oc = o - center;
  double t0, t1;
  if (!Roots(d.squaredNorm(), 2.0 * oc.dot(d), oc.squaredNorm() - r * r, &t0, &t1)) return;
  for (double t : {t0, t1}) {
    if (t > kMinT) {
      Consider(t, (oc + t * d) / r, hit);
      return;
    }
  }
}

void IntersectBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& half,
                  Hit* hit) {
  double t_near = -kInf, t_far = kInf;
  int axis_near = 0, axis_far = 0;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-15) {
      if (std::abs(o[i]) > half[i]) return;
      continue;
    }
    double t1 = (-half[i] - o[i]) / d[i];
    double t2 = (half[i] - o[i]) / d[i];
    if (t1 > t2) std::swap(t1, t2);
    if (t1 > t_near) {
      t_near = t1;
      axis_near = i;
    }
    if (t2 < t_far) {
      t_far = t2;
      axis_far = i;
    }
  }
  if (t_near > t_far || t_far <= kMinT) return;
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  if (t_near > kMinT) {
    n[axis_near] = d[axis_near] > 0.0 ? -1.0 : 1.0;
    Consider(t_near, n, hit);
  } else {  // inside the box: the exit face
    n[axis_far] = d[axis_far] > 0.0 ? 1.0 : -1.0;
    Consider(t_far, n, hit);
  }
}

// The lateral surface of the cylinder x² + y² = r², |z| ≤ half.
void IntersectTube(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double r, double half,
                   Hit* hit) {
  double t0, t1;
  const double a = d.x() * d.x() + d.y() * d.y();
  if (!Roots(a, 2.0 * (o.x() * d.x() + o.y() * d.y()), o.x() * o.x() + o.y() * o.y() - r * r, &t0,
             &t1)) {
    return;
  }
  for (double t : {t0, t1}) {
    const Eigen::Vector3d p = o + t * d;
    if (t > kMinT && std::abs(p.z()) <= half) {
      Consider(t, Eigen::Vector3d(p.x() / r, p.y() / r, 0.0), hit);
      return;
    }
  }
}

void IntersectCylinder(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double r, double half,
                       Hit* hit) {
  IntersectTube(o, d, r, half, hit);
  if (std::abs(d.z()) > 1e-15) {
    for (double z0 : {-half, half}) {
      const double t = (z0 - o.z()) / d.z();
      const Eigen::Vector3d p = o + t * d;
      if (p.x() * p.x() + p.y() * p.y() <= r * r) {
        Consider(t, Eigen::Vector3d(0, 0, z0 > 0 ? 1.0 : -1.0), hit);
      }
    }
  }
}

void IntersectCapsule(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double r, double half,
                      Hit* hit) {
  IntersectTube(o, d, r, half, hit);
  IntersectSphere(o, d, Eigen::Vector3d(0, 0, half), r, hit);
  IntersectSphere(o, d, Eigen::Vector3d(0, 0, -half), r, hit);
}

void IntersectMesh(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                   const models::TriangleMesh& mesh, Hit* hit) {
  for (const Eigen::Vector3i& tri : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[tri[0]];
    const Eigen::Vector3d e1 = mesh.vertices[tri[1]] - a;
    const Eigen::Vector3d e2 = mesh.vertices[tri[2]] - a;
    // Möller–Trumbore.
    const Eigen::Vector3d pv = d.cross(e2);
    const double det = e1.dot(pv);
    if (std::abs(det) < 1e-18) continue;
    const double inv = 1.0 / det;
    const Eigen::Vector3d tv = o - a;
    const double u = tv.dot(pv) * inv;
    if (u < 0.0 || u > 1.0) continue;
    const Eigen::Vector3d qv = tv.cross(e1);
    const double v = d.dot(qv) * inv;
    if (v < 0.0 || u + v > 1.0) continue;
    const double t = e2.dot(qv) * inv;
    if (t > kMinT && t < hit->t) Consider(t, e1.cross(e2).normalized(), hit);
  }
}

// Ray o + t d (shape frame) against one shape.
void Intersect(const models::Shape& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
               Hit* hit) {
  switch (s.type) {
    case models::ShapeType::kSphere:
      IntersectSphere(o, d, Eigen::Vector3d::Zero(), s.radius, hit);
      break;
    case models::ShapeType::kBox:
      IntersectBox(o, d, 0.5 * s.box_size, hit);
      break;
    case models::ShapeType::kCylinder:
      IntersectCylinder(o, d, s.radius, 0.5 * s.length, hit);
      break;
    case models::ShapeType::kCapsule:
      IntersectCapsule(o, d, s.radius, 0.5 * s.length, hit);
      break;
    case models::ShapeType::kMesh:
      if (s.mesh) IntersectMesh(o, d, *s.mesh, hit);
      break;
  }
}

double BoundingRadius(const models::Shape& s) {
  switch (s.type) {
    case models::ShapeType::kSphere:
      return s.radius;
    case models::ShapeType::kBox:
      return 0.5 * s.box_size.norm();
    case models::ShapeType::kCylinder:
      return std::hypot(s.radius, 0.5 * s.length);
    case models::ShapeType::kCapsule:
      return s.radius + 0.5 * s.length;
    case models::ShapeType::kMesh: {
      double r = 0.0;
      if (s.mesh) {
        for (const Eigen::Vector3d& v : s.mesh->vertices) r = std::max(r, v.norm());
      }
      return r;
    }
  }
  return 0.0;
}

// A shape placed for one render: its pose in C and its pixel rectangle.
struct Placed {
  const models::Shape* shape = nullptr;
  Eigen::Isometry3d X_SC;
  Eigen::Matrix3d R_CS;
  int u0 = 0, u1 = -1, v0 = 0, v1 = -1;  // inclusive pixel range that may see it
};

}  // namespace

bool CameraIntrinsics::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (width < 1 || height < 1) {
    return fail("camera width and height must be ≥ 1, got " + std::to_string(width) + " × " +
                std::to_string(height));
  }
  if (!(fx > 0.0) || !(fy > 0.0) || !std::isfinite(fx) || !std::isfinite(fy)) {
    return fail("camera focal lengths must be > 0");
  }
  if (!std::isfinite(cx) || !std::isfinite(cy)) return fail("camera principal point not finite");
  if (!(min_depth_m >= 0.0) || !(max_depth_m > min_depth_m) || !std::isfinite(max_depth_m)) {
    return fail("camera depth range must satisfy 0 ≤ min_depth_m < max_depth_m < ∞");
  }
  return true;
}

bool DepthNoiseOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(sigma_per_m >= 0.0) || !std::isfinite(sigma_per_m)) {
    return fail("noise.sigma_per_m must be finite and ≥ 0, got " + std::to_string(sigma_per_m));
  }
  if (!(grazing_start_rad >= 0.0 && grazing_start_rad <= M_PI / 2)) {
    return fail("noise.grazing_start_rad must be in [0, π/2]");
  }
  if (!(grazing_end_rad >= grazing_start_rad && grazing_end_rad <= M_PI / 2)) {
    return fail("noise.grazing_end_rad must be in [grazing_start_rad, π/2]");
  }
  if (!(dropout_probability >= 0.0 && dropout_probability <= 1.0)) {
    return fail("noise.dropout_probability must be in [0, 1]");
  }
  return true;
}

bool DepthCameraOptions::IsValid(std::string* why) const {
  return intrinsics.IsValid(why) && noise.IsValid(why);
}

DepthCamera::DepthCamera(const models::KinematicModel& model, DepthCameraOptions options)
    : options_(std::move(options)), num_bodies_(model.num_bodies()) {
  std::string why;
  FG_THROW_UNLESS(options_.IsValid(&why), "DepthCamera: ", why);
  for (int b = 0; b < model.num_bodies(); ++b) {
    for (const models::Shape& s : model.body(b).collision) {
      const bool ok =
          s.type == models::ShapeType::kMesh
              ? s.mesh != nullptr
              : (s.type == models::ShapeType::kBox
                     ? s.box_size.minCoeff() > 0.0
                     : s.radius > 0.0 && (s.type == models::ShapeType::kSphere || s.length >= 0.0));
      FG_THROW_UNLESS(ok, "DepthCamera: shape '", s.name, "' of body '", model.body(b).name,
                      "' has a non-positive size");
      shapes_.push_back(ShapeRef{b, s, BoundingRadius(s)});
    }
  }
}

PointCloud DepthCamera::Render(const models::KinematicState& state,
                               const Eigen::Isometry3d& X_WC) const {
  std::mt19937 rng(options_.seed);
  return Render(state, X_WC, &rng);
}

PointCloud DepthCamera::Render(const models::KinematicState& state, const Eigen::Isometry3d& X_WC,
                               std::mt19937* rng) const {
  FG_THROW_UNLESS(state.model().num_bodies() == num_bodies_, "DepthCamera::Render: the state has ",
                  state.model().num_bodies(), " bodies, the camera's model ", num_bodies_);
  FG_THROW_UNLESS(X_WC.matrix().allFinite(), "DepthCamera::Render: X_WC is not finite");
  FG_DEMAND(rng != nullptr);
  const CameraIntrinsics& K = options_.intrinsics;
  const DepthNoiseOptions& noise = options_.noise;
  const Eigen::Isometry3d X_CW = X_WC.inverse();

  // Place the shapes and find the pixels each can cover, from its bounding sphere.
  std::vector<Placed> placed;
  placed.reserve(shapes_.size());
  for (const ShapeRef& ref : shapes_) {
    Placed p;
    p.shape = &ref.shape;
    const Eigen::Isometry3d X_CS = X_CW * state.X_WB(ref.body) * ref.shape.X_BS;
    p.X_SC = X_CS.inverse();
    p.R_CS = X_CS.linear();
    const Eigen::Vector3d c = X_CS.translation();
    const double rad = ref.bounding_radius;
    // Behind the camera, or wholly beyond the range (nearer than min_depth still occludes).
    if (c.z() + rad <= 0.0 || c.z() - rad > K.max_depth_m) continue;
    if (c.z() - rad > 1e-3) {
      double umin = kInf, umax = -kInf, vmin = kInf, vmax = -kInf;
      for (int corner = 0; corner < 8; ++corner) {
        const Eigen::Vector3d q =
            c +
            rad * Eigen::Vector3d(corner & 1 ? 1 : -1, corner & 2 ? 1 : -1, corner & 4 ? 1 : -1);
        const double u = K.fx * q.x() / q.z() + K.cx, v = K.fy * q.y() / q.z() + K.cy;
        umin = std::min(umin, u);
        umax = std::max(umax, u);
        vmin = std::min(vmin, v);
        vmax = std::max(vmax, v);
      }
      p.u0 = std::max(0, static_cast<int>(std::floor(umin)));
      p.u1 = std::min(K.width - 1, static_cast<int>(std::ceil(umax)));
      p.v0 = std::max(0, static_cast<int>(std::floor(vmin)));
      p.v1 = std::min(K.height - 1, static_cast<int>(std::ceil(vmax)));
      if (p.u0 > p.u1 || p.v0 > p.v1) continue;
    } else {  // the sphere reaches behind the camera: every pixel may see it
      p.u0 = 0;
      p.u1 = K.width - 1;
      p.v0 = 0;
      p.v1 = K.height - 1;
    }
    placed.push_back(p);
  }

  PointCloud cloud;
  cloud.width = K.width;
  cloud.height = K.height;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cloud.points.assign(static_cast<size_t>(K.width) * K.height, Eigen::Vector3f::Constant(nan));
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<const Placed*> row_shapes;
  for (int v = 0; v < K.height; ++v) {
    row_shapes.clear();
    for (const Placed& p : placed) {
      if (v >= p.v0 && v <= p.v1) row_shapes.push_back(&p);
    }
    if (row_shapes.empty()) continue;
    for (int u = 0; u < K.width; ++u) {
      const Eigen::Vector3d d_C((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
      Hit best;
      const Placed* best_shape = nullptr;
      for (const Placed* p : row_shapes) {
        if (u < p->u0 || u > p->u1) continue;
        const double before = best.t;
        Intersect(*p->shape, p->X_SC.translation(), p->X_SC.linear() * d_C, &best);
        if (best.t < before) best_shape = p;
      }
      if (!best_shape) continue;
      double z = best.t;
      if (z < K.min_depth_m || z > K.max_depth_m) continue;
      if (noise.enabled) {
        const Eigen::Vector3d n_C = best_shape->R_CS * best.n_S;
        const double cos_incidence = std::min(1.0, std::abs(n_C.dot(d_C)) / d_C.norm());
        const double theta = std::acos(cos_incidence);
        if (theta >= noise.grazing_start_rad) {
          const double span = noise.grazing_end_rad - noise.grazing_start_rad;
          const double p_drop =
              span > 0.0 ? std::min(1.0, (theta - noise.grazing_start_rad) / span) : 1.0;
          if (uniform(*rng) < p_drop) continue;
        }
        if (noise.dropout_probability > 0.0 && uniform(*rng) < noise.dropout_probability) {
          continue;
        }
        z += noise.sigma_per_m * z * z * gauss(*rng);
        if (!(z > 0.0)) continue;
      }
      cloud.points[static_cast<size_t>(v) * K.width + u] = (d_C * z).cast<float>();
    }
  }
  return cloud;
}

double DepthCamera::RayDepth(const models::KinematicState& state, const Eigen::Isometry3d& X_WC,
                             double u, double v) const {
  FG_THROW_UNLESS(state.model().num_bodies() == num_bodies_,
                  "DepthCamera::RayDepth: the state has ", state.model().num_bodies(),
                  " bodies, the camera's model ", num_bodies_);
  const CameraIntrinsics& K = options_.intrinsics;
  const Eigen::Vector3d d_C((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
  const Eigen::Isometry3d X_CW = X_WC.inverse();
  Hit best;
  for (const ShapeRef& ref : shapes_) {
    const Eigen::Isometry3d X_SC = (X_CW * state.X_WB(ref.body) * ref.shape.X_BS).inverse();
    Intersect(ref.shape, X_SC.translation(), X_SC.linear() * d_C, &best);
  }
  return best.t;
}

Eigen::Isometry3d LookAt(const Eigen::Vector3d& p_WC, const Eigen::Vector3d& p_W_target,
                         const Eigen::Vector3d& up_W) {
  const Eigen::Vector3d forward = p_W_target - p_WC;
  FG_THROW_UNLESS(forward.norm() > 1e-9, "LookAt: the camera and the target coincide");
  const Eigen::Vector3d z = forward.normalized();
  const Eigen::Vector3d right = z.cross(up_W);
  FG_THROW_UNLESS(right.norm() > 1e-9 * std::max(1.0, up_W.norm()),
                  "LookAt: the view direction is parallel to up_W");
  const Eigen::Vector3d x = right.normalized();
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear().col(0) = x;
  X_WC.linear().col(1) = z.cross(x);  // image y points down
  X_WC.linear().col(2) = z;
  X_WC.translation() = p_WC;
  return X_WC;
}

}  // namespace fg::perception
