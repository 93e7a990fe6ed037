// Force closure and the Ferrari–Canny ε (paper §II-A) on configurations whose answers are
// known: derived by hand in the comments, and cross-checked by a brute-force facet enumeration
// that does not use qhull.

#include "fg/planning/grasp_quality.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <limits>
#include <vector>

#include "fg/models/error.h"

namespace fg::planning {
namespace {

using Eigen::Vector3d;
using Matrix6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

// A contact on the unit sphere at direction d, pushing toward the centre.
GraspContact OnUnitSphere(const Vector3d& d) {
  GraspContact c;
  c.p_OC = d.normalized();
  c.n_O = -c.p_OC;
  return c;
}

// Torques about the origin (the sphere's centre), λ = 1 m: the wrenches of the comments.
GraspQualityOptions SphereOptions(double mu, int edges, double gamma = 0.0) {
  GraspQualityOptions o;
  o.friction_coefficient = mu;
  o.num_cone_edges = edges;
  o.torsional_friction_m = gamma;
  o.torque_reference_O = Vector3d::Zero();
  o.torque_length_m = 1.0;
  return o;
}

std::vector<GraspContact> AxisContacts(const std::vector<Vector3d>& directions) {
  std::vector<GraspContact> contacts;
  for (const Vector3d& d : directions) contacts.push_back(OnUnitSphere(d));
  return contacts;
}

// Independent reference: the inradius of conv(W) about the origin (assumed inside) as the
// smallest distance of a supporting hyperplane through 6 of the points. Every facet of a 6-D
// polytope contains 6 affinely independent vertices; a hyperplane u·w = 1 through 6 points is
// supporting if no point has u·w > 1, and its distance from the origin is 1/|u|.
double BruteForceInradius(const Matrix6X& W) {
  const int n = static_cast<int>(W.cols());
  double best = std::numeric_limits<double>::infinity();
  int idx[6] = {0, 1, 2, 3, 4, 5};
  while (true) {
    Eigen::Matrix<double, 6, 6> A;
    for (int r = 0; r < 6; ++r) A.row(r) = W.col(idx[r]).transpose();
    const Eigen::FullPivLU<Eigen::Matrix<double, 6, 6>> lu(A);
    if (lu.rank() == 6) {
      const Vector6d u = lu.solve(Vector6d::Ones());
      if ((u.transpose() * W).maxCoeff() <= 1.0 + 1e-10) best = std::min(best, 1.0 / u.norm());
    }
    int i = 5;
    while (i >= 0 && idx[i] == n - 6 + i) --i;
    if (i < 0) break;
    ++idx[i];
    for (int j = i + 1; j < 6; ++j) idx[j] = idx[j - 1] + 1;
  }
  return best;
}

TEST(GraspQualityTest, OptionsAreValidated) {
  std::string why;
  EXPECT_TRUE(GraspQualityOptions().IsValid(&why)) << why;
  GraspQualityOptions o;
  o.friction_coefficient = -0.1;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("friction_coefficient"), std::string::npos) << why;
  o = GraspQualityOptions();
  o.num_cone_edges = 2;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("num_cone_edges = 2"), std::string::npos) << why;
  o = GraspQualityOptions();
  o.torque_length_m = -1.0;
  EXPECT_FALSE(o.IsValid(&why));
  o = GraspQualityOptions();
  o.torsional_friction_m = std::nan("");
  EXPECT_FALSE(o.IsValid(&why));
  o = GraspQualityOptions();
  o.rank_tolerance = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  // Invalid options are bad input: thrown, not a status.
  o = GraspQualityOptions();
  o.num_cone_edges = 1000;
  EXPECT_THROW(EvaluateGraspQuality(AxisContacts({Vector3d::UnitX(), -Vector3d::UnitX()}), o),
               InputError);
}

TEST(GraspQualityTest, BadContactsThrow) {
  std::vector<GraspContact> contacts = AxisContacts({Vector3d::UnitX(), -Vector3d::UnitX()});
  contacts[1].n_O = Vector3d(2.0, 0.0, 0.0);  // not unit
  EXPECT_THROW(EvaluateGraspQuality(contacts, GraspQualityOptions()), InputError);
  contacts[1].n_O = Vector3d(std::nan(""), 0.0, 0.0);
  EXPECT_THROW(EvaluateGraspQuality(contacts, GraspQualityOptions()), InputError);
  contacts[1] = OnUnitSphere(-Vector3d::UnitX());
  contacts[1].penetration_m = -1e-3;
  EXPECT_THROW(EvaluateGraspQuality(contacts, GraspQualityOptions()), InputError);
  Matrix6X W = Matrix6X::Identity(6, 7);
  W(0, 6) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(EvaluateWrenchHull(W, GraspQualityOptions()), InputError);
}

TEST(GraspQualityTest, NoOrOneContactIsNotClosure) {
  const GraspQuality none = EvaluateGraspQuality({}, GraspQualityOptions());
  EXPECT_EQ(none.status, GraspQualityStatus::kTooFewContacts);
  EXPECT_FALSE(none.force_closure());
  EXPECT_EQ(none.quality, 0.0);

  const GraspQuality one =
      EvaluateGraspQuality(AxisContacts({Vector3d::UnitZ()}), SphereOptions(0.5, 8));
  EXPECT_EQ(one.status, GraspQualityStatus::kTooFewContacts) << one.message;
  EXPECT_FALSE(one.force_closure());
  EXPECT_EQ(one.epsilon, 0.0);
  EXPECT_EQ(one.quality, 0.0);
  EXPECT_EQ(one.num_wrenches, 8);
  // The hull part alone on one contact's wrenches: they span 3 dimensions (f ∈ R³, τ = p × f).
  const GraspQuality hull = EvaluateWrenchHull(
      PrimitiveWrenches(AxisContacts({Vector3d::UnitZ()}), SphereOptions(0.5, 8)),
      SphereOptions(0.5, 8));
  EXPECT_EQ(hull.status, GraspQualityStatus::kRankDeficient) << hull.message;
  EXPECT_EQ(hull.wrench_rank, 3);
}

// Two antipodal hard fingers (point contacts with friction) at ±x cannot resist a moment about
// the x axis: every wrench has τ_x = (p × f)_x = 0 because p ∥ x. Their wrenches span only 5
// dimensions — no force closure in 3-D whatever μ is, and the result says so without qhull.
TEST(GraspQualityTest, TwoAntipodalHardFingersCannotResistTwist) {
  const auto contacts = AxisContacts({Vector3d::UnitX(), -Vector3d::UnitX()});
  const GraspQuality r = EvaluateGraspQuality(contacts, SphereOptions(0.5, 8));
  EXPECT_EQ(r.status, GraspQualityStatus::kRankDeficient) << r.message;
  EXPECT_EQ(r.wrench_rank, 5);
  EXPECT_FALSE(r.force_closure());
  EXPECT_EQ(r.quality, 0.0);
  EXPECT_NE(r.message.find("5 of 6"), std::string::npos) << r.message;
}

// Two antipodal soft fingers at ±x on the unit sphere, μ, m = 4, torsional friction γ, torques
// about the centre with λ = 1.
//
// Cone edges: the tangents of n = ∓x are ±y and ±z. Contact σ = ±1 at p = σx, n = −σx, edge
// s·e_l (s = ±1, l ∈ {y, z}): f = −σ x + μ s e_l, τ = p × f ± γ n = σ s μ (x × e_l) + τ_x x with
// τ_x = ±γ for each. In coordinates Y = (f_x, f_y, f_z, τ_y, τ_z) and τ_x:
//   edge along y: Y = (−σ, μs, 0, 0, σsμ);  edge along z: Y = (−σ, 0, μs, −σsμ, 0).
// τ_x takes both values ±γ for every Y, so the hull is the product K × [−γ, γ] with
// K = conv{Y}. A ball fits in a product iff it fits in each factor, so ε = min(r_K, γ).
// r_K: K contains the averages ±e_fx (same contact, s = ±1), ±μ e_fy, ±μ e_fz (same s, both σ),
// ±μ e_τy, ±μ e_τz (opposite σ and s): a cross-polytope with half-axes 1, μ, μ, μ, μ, whose
// inradius is 1/√(1 + 4/μ²) = μ/√(μ² + 4). The hyperplane u = (μ, 1, 1, −1, 1) supports K:
// for both edge families u·Y = μ(−σ + s + σs) ∈ {μ, μ, μ, −3μ}, so r_K ≤ μ/|u| = μ/√(μ² + 4).
// Hence r_K = μ/√(μ² + 4) exactly, and ε = min(γ, μ/√(μ² + 4)).
TEST(GraspQualityTest, TwoAntipodalSoftFingersWithFrictionAreClosure) {
  const auto contacts = AxisContacts({Vector3d::UnitX(), -Vector3d::UnitX()});
  const double mu = 0.5;
  // γ = 0.1 < μ/√(μ² + 4) = 0.2425…: the twist is the weak direction, ε = γ.
  const GraspQuality twist = EvaluateGraspQuality(contacts, SphereOptions(mu, 4, 0.1));
  ASSERT_EQ(twist.status, GraspQualityStatus::kForceClosure) << twist.message;
  EXPECT_NEAR(twist.epsilon, 0.1, 1e-9);
  EXPECT_NEAR(twist.quality, -0.1, 1e-9);
  EXPECT_NEAR(std::abs(twist.weakest_direction[3]), 1.0, 1e-9) << twist.weakest_direction;
  // γ = 1 > μ/√(μ² + 4): ε = μ/√(μ² + 4) = 0.5/√4.25.
  const GraspQuality cone = EvaluateGraspQuality(contacts, SphereOptions(mu, 4, 1.0));
  ASSERT_EQ(cone.status, GraspQualityStatus::kForceClosure) << cone.message;
  EXPECT_NEAR(cone.epsilon, mu / std::sqrt(mu * mu + 4.0), 1e-9);
  EXPECT_NEAR(cone.epsilon, 0.242535625036333, 1e-12);
  EXPECT_NEAR(cone.quality, -cone.epsilon, 0.0);
  EXPECT_NEAR(BruteForceInradius(PrimitiveWrenches(contacts, SphereOptions(mu, 4, 1.0))),
              cone.epsilon, 1e-9);
}

// Without friction the same pair pushes only along ±x: forces span 1 dimension (2 with a
// torsion term, which friction would have to provide anyway). No closure.
TEST(GraspQualityTest, TwoAntipodalWithoutFrictionAreNotClosure) {
  const auto contacts = AxisContacts({Vector3d::UnitX(), -Vector3d::UnitX()});
  const GraspQuality hard = EvaluateGraspQuality(contacts, SphereOptions(0.0, 8));
  EXPECT_EQ(hard.status, GraspQualityStatus::kRankDeficient) << hard.message;
  EXPECT_EQ(hard.num_wrenches, 2);
  EXPECT_EQ(hard.wrench_rank, 1);
  EXPECT_FALSE(hard.force_closure());
  const GraspQuality soft = EvaluateGraspQuality(contacts, SphereOptions(0.0, 8, 0.1));
  EXPECT_EQ(soft.status, GraspQualityStatus::kRankDeficient) << soft.message;
  EXPECT_EQ(soft.wrench_rank, 2);
  EXPECT_FALSE(soft.force_closure());
}

// Six contacts at ±x, ±y, ±z on the unit sphere, m = 4 (edges along the two other axes),
// torques about the centre, λ = 1. Contact on axis k (p = σ e_k), edge s·e_l:
//   w = (−σ e_k + μ s e_l ; σ s μ e_k × e_l),   e_k × e_l = ±e_m, {k, l, m} = {x, y, z}.
// Upper bound: every wrench's torque has exactly one non-zero component, ±μ, so the hull's
// projection on the torque space is the octahedron conv{±μ e_m}, of inradius μ/√3; a ball in
// the hull projects into it, so ε ≤ μ/√3 (attained at u = (0; 1, 1, 1)/√3).
// Lower bound: group the 24 wrenches by m: the 8 with torque along e_m live in the coordinates
// (f_k, f_l, τ_m), where (k, l) = cyclic predecessors of m. With u = (a; b) their support is
//   h_m = max(μ b_m + max(|a_k − μ a_l|, |μ a_k + a_l|), −μ b_m + max(|a_k + μ a_l|, |μ a_k −
//   a_l|))
// and each inner max is the ∞-norm of a 2-vector of 2-norm √(1 + μ²)·ρ_m, ρ_m = |(a_k, a_l)|,
// so h_m ≥ μ|b_m| + κ ρ_m with κ = √((1 + μ²)/2). Then
//   h(u)² ≥ max_m h_m² ≥ (1/3) Σ_m (μ² b_m² + κ² ρ_m²) = (μ²|b|² + (1 + μ²)|a|²)/3 ≥ μ²|u|²/3,
// since Σ_m ρ_m² = 2|a|². So h(u) ≥ (μ/√3)|u| for every u: ε = μ/√3 exactly, for every μ > 0.
TEST(GraspQualityTest, SixContactsOnTheAxesHaveEpsilonMuOverRootThree) {
  const auto contacts = AxisContacts({Vector3d::UnitX(), -Vector3d::UnitX(), Vector3d::UnitY(),
                                      -Vector3d::UnitY(), Vector3d::UnitZ(), -Vector3d::UnitZ()});
  for (const double mu : {0.25, 0.5, 1.0, 1.5}) {
    const GraspQuality r = EvaluateGraspQuality(contacts, SphereOptions(mu, 4));
    ASSERT_EQ(r.status, GraspQualityStatus::kForceClosure) << "mu = " << mu << ": " << r.message;
    EXPECT_NEAR(r.epsilon, mu / std::sqrt(3.0), 1e-9) << "mu = " << mu;
    EXPECT_EQ(r.quality, -r.epsilon);
    EXPECT_EQ(r.num_wrenches, 24);
  }
  EXPECT_NEAR(EvaluateGraspQuality(contacts, SphereOptions(0.5, 4)).epsilon, 0.288675134594813,
              1e-12);
  EXPECT_NEAR(BruteForceInradius(PrimitiveWrenches(contacts, SphereOptions(0.5, 4))),
              0.5 / std::sqrt(3.0), 1e-9);
  // The default options (torques about the contacts' centroid, λ = their largest distance from
  // it) are the same here: the centroid is the centre and every contact is 1 m from it.
  GraspQualityOptions automatic;
  automatic.friction_coefficient = 0.5;
  automatic.num_cone_edges = 4;
  const GraspQuality a = EvaluateGraspQuality(contacts, automatic);
  EXPECT_NEAR(a.epsilon, 0.5 / std::sqrt(3.0), 1e-9);
  EXPECT_DOUBLE_EQ(a.torque_length_m, 1.0);
  // Frictionless contacts on a sphere all point through the centre: no torque, no closure.
  const GraspQuality frictionless = EvaluateGraspQuality(contacts, SphereOptions(0.0, 4));
  EXPECT_EQ(frictionless.status, GraspQualityStatus::kRankDeficient);
  EXPECT_EQ(frictionless.wrench_rank, 3);
}

// Four contacts at ±x, ±y on the unit sphere, m = 4, λ = 1.
// Upper bound, as for six contacts: each torque has one non-zero component ±μ, so ε ≤ μ/√3,
// and u = (0; 1, 1, 1)/√3 has support μ/√3 (every wrench gives ±μ/√3).
// Lower bound: the hull contains the averages ±e_fx, ±e_fy (one contact, edges s = ±1),
// ±μ e_fz (±x contacts, both z edges of equal s), ±μ e_τ (opposite contacts, opposite edges):
// a cross-polytope with half-axes 1, 1, μ, μ, μ, μ, of inradius μ/√(2μ² + 4).
// The exact value, μ/√3 (the upper bound is attained), is confirmed by the brute-force facet
// enumeration rather than by hand.
TEST(GraspQualityTest, FourContactsOnTheEquator) {
  const auto contacts =
      AxisContacts({Vector3d::UnitX(), -Vector3d::UnitX(), Vector3d::UnitY(), -Vector3d::UnitY()});
  for (const double mu : {0.25, 0.5, 1.0}) {
    const GraspQuality r = EvaluateGraspQuality(contacts, SphereOptions(mu, 4));
    ASSERT_EQ(r.status, GraspQualityStatus::kForceClosure) << r.message;
    EXPECT_LE(r.epsilon, mu / std::sqrt(3.0) + 1e-12);
    EXPECT_GE(r.epsilon, mu / std::sqrt(2.0 * mu * mu + 4.0) - 1e-12);
    const double reference = BruteForceInradius(PrimitiveWrenches(contacts, SphereOptions(mu, 4)));
    EXPECT_NEAR(r.epsilon, reference, 1e-9) << "mu = " << mu;
    EXPECT_NEAR(r.epsilon, mu / std::sqrt(3.0), 1e-9) << "mu = " << mu;
  }
}

// Three contacts at +x, −x, +y on the unit sphere, μ = 1/2, m = 4, λ = 1. With the tangent
// frames of grasp_quality.cc (t1 = projection of the least-aligned axis, t2 = n × t1) the 12
// wrenches (f; τ) are
//   +x: (−1, ±½, 0; 0, 0, ±½), (−1, 0, ∓½; 0, ±½, 0)
//   −x: ( 1, ±½, 0; 0, 0, ∓½), ( 1, 0, ±½; 0, ±½, 0)
//   +y: (±½, −1, 0; 0, 0, ∓½), ( 0, −1, ±½; ±½, 0, 0)
// and v = (−1, 2, 2; −8, 2, −2) gives v·w = 1, 1, 1, 1 (+x), 1, −3, 1, −3 (−x),
// −3/2, −5/2, −5, 1 (+y) (upper sign first): a supporting hyperplane v·w ≤ 1 through seven
// of them, at distance 1/|v| = 1/√81 = 1/9 from the origin. So ε ≤ 1/9; that no facet is nearer (ε
// = 1/9 exactly) is confirmed by the brute-force enumeration.
TEST(GraspQualityTest, ThreeContactsOnTheSphere) {
  const auto contacts = AxisContacts({Vector3d::UnitX(), -Vector3d::UnitX(), Vector3d::UnitY()});
  const GraspQualityOptions options = SphereOptions(0.5, 4);
  const Matrix6X W = PrimitiveWrenches(contacts, options);
  Vector6d v;
  v << -1, 2, 2, -8, 2, -2;
  const Eigen::RowVectorXd support = v.transpose() * W;
  EXPECT_NEAR(support.maxCoeff(), 1.0, 1e-12) << support;
  EXPECT_EQ((support.array() > 1.0 - 1e-12).count(), 7) << support;
  const GraspQuality r = EvaluateGraspQuality(contacts, options);
  ASSERT_EQ(r.status, GraspQualityStatus::kForceClosure) << r.message;
  EXPECT_NEAR(r.epsilon, 1.0 / 9.0, 1e-9);
  EXPECT_NEAR(BruteForceInradius(W), 1.0 / 9.0, 1e-9);
  // qhull's nearest facet is a supporting hyperplane at 1/9 through six or more wrenches (the
  // hand-derived one, or one of its mirror images: the contacts are symmetric).
  EXPECT_NEAR(r.weakest_direction.norm(), 1.0, 1e-12);
  const Eigen::RowVectorXd on = r.weakest_direction.transpose() * W;
  EXPECT_NEAR(on.maxCoeff(), 1.0 / 9.0, 1e-9) << on;
  EXPECT_GE((on.array() > 1.0 / 9.0 - 1e-9).count(), 6) << on;
}

// Four contacts toward a regular tetrahedron's vertices: frictionless, they cannot produce any
// torque (normals through the centre); with friction they close the grasp.
TEST(GraspQualityTest, TetrahedronContacts) {
  const auto contacts = AxisContacts(
      {Vector3d(1, 1, 1), Vector3d(1, -1, -1), Vector3d(-1, 1, -1), Vector3d(-1, -1, 1)});
  const GraspQuality frictionless = EvaluateGraspQuality(contacts, SphereOptions(0.0, 4));
  EXPECT_EQ(frictionless.status, GraspQualityStatus::kRankDeficient);
  EXPECT_EQ(frictionless.wrench_rank, 3);
  const GraspQualityOptions options = SphereOptions(0.5, 4);
  const GraspQuality r = EvaluateGraspQuality(contacts, options);
  ASSERT_EQ(r.status, GraspQualityStatus::kForceClosure) << r.message;
  EXPECT_NEAR(r.epsilon, BruteForceInradius(PrimitiveWrenches(contacts, options)), 1e-9);
  EXPECT_EQ(r.quality, -r.epsilon);
}

// Contacts at +x, +y, +z only push toward −(1, 1, 1): every wrench has f·(1, 1, 1)/√3 ≤
// (μ − 1)/√3, so for μ < 1 the origin is outside (q > 0, and q is at most the distance to the
// wrenches' mean, (−1/3, −1/3, −1/3; 0, 0, 0), i.e. 1/√3); at μ = 1 the hyperplane
// f·(1, 1, 1) = 0 supports the hull through the origin: on the boundary, q = 0.
TEST(GraspQualityTest, OriginOutsideAndOnTheBoundary) {
  const auto contacts = AxisContacts({Vector3d::UnitX(), Vector3d::UnitY(), Vector3d::UnitZ()});
  const GraspQuality outside = EvaluateGraspQuality(contacts, SphereOptions(0.5, 4));
  EXPECT_EQ(outside.status, GraspQualityStatus::kOriginOutside) << outside.message;
  EXPECT_GT(outside.quality, 0.0);
  EXPECT_LE(outside.quality, 1.0 / std::sqrt(3.0) + 1e-12);
  EXPECT_EQ(outside.epsilon, 0.0);
  EXPECT_FALSE(outside.force_closure());
  const GraspQuality boundary = EvaluateGraspQuality(contacts, SphereOptions(1.0, 4));
  EXPECT_EQ(boundary.status, GraspQualityStatus::kOriginOnBoundary) << boundary.message;
  EXPECT_EQ(boundary.quality, 0.0);
  EXPECT_FALSE(boundary.force_closure());
}

// ε is a property of the grasp, not of where the object frame is: moving contacts and the
// torque reference together leaves the wrenches, hence ε, unchanged.
TEST(GraspQualityTest, TranslatingTheFrameKeepsEpsilon) {
  auto contacts = AxisContacts({Vector3d::UnitX(), -Vector3d::UnitX(), Vector3d::UnitY(),
                                -Vector3d::UnitY(), Vector3d::UnitZ()});
  GraspQualityOptions options = SphereOptions(0.7, 6);
  const GraspQuality before = EvaluateGraspQuality(contacts, options);
  ASSERT_TRUE(before.force_closure()) << before.message;
  const Vector3d offset(0.3, -1.2, 2.5);
  for (GraspContact& c : contacts) c.p_OC += offset;
  options.torque_reference_O = offset;
  const GraspQuality after = EvaluateGraspQuality(contacts, options);
  ASSERT_TRUE(after.force_closure()) << after.message;
  EXPECT_NEAR(after.epsilon, before.epsilon, 1e-9);
  // More cone edges approximate the cone better: the hull grows, ε does not shrink.
  options.num_cone_edges = 12;
  EXPECT_GE(EvaluateGraspQuality(contacts, options).epsilon, before.epsilon - 1e-12);
}

// Degenerate sets where qhull would fail: all wrenches on a hyperplane off the origin.
TEST(GraspQualityTest, FlatWrenchSetIsReportedNotThrown) {
  Matrix6X W(6, 8);
  for (int i = 0; i < 8; ++i) {
    W.col(i) << 1.0, std::cos(i), std::sin(i), std::cos(2 * i), std::sin(3 * i), 0.1 * i;
  }
  const GraspQuality r = EvaluateWrenchHull(W, GraspQualityOptions());
  EXPECT_EQ(r.status, GraspQualityStatus::kRankDeficient) << r.message;
  EXPECT_FALSE(r.force_closure());
  EXPECT_EQ(r.quality, 0.0);
  // Too few points for a 6-D hull (six can at most span a 5-simplex).
  const GraspQuality few = EvaluateWrenchHull(Matrix6X::Identity(6, 6), GraspQualityOptions());
  EXPECT_EQ(few.status, GraspQualityStatus::kRankDeficient) << few.message;
  // Duplicated points and an interior origin: the hull of ±e_i, each twice.
  Matrix6X cross(6, 24);
  for (int i = 0; i < 6; ++i) {
    for (int copy = 0; copy < 2; ++copy) {
      cross.col(4 * i + 2 * copy) = Vector6d::Unit(i);
      cross.col(4 * i + 2 * copy + 1) = -Vector6d::Unit(i);
    }
  }
  const GraspQuality c = EvaluateWrenchHull(cross, GraspQualityOptions());
  ASSERT_EQ(c.status, GraspQualityStatus::kForceClosure) << c.message;
  EXPECT_NEAR(c.epsilon, 1.0 / std::sqrt(6.0), 1e-12);  // cross-polytope inradius 1/√6
}

// Two contacts 1e-10 m apart (a finger's two segments touching at one point; qhull's merged
// hull stopped with a precision error, QH6271, on them): the origin's distance to the hull is
// that of the same hull without the duplicate contact's wrenches. The contacts are a grasp of
// the basket's handle from the sampler.
TEST(GraspQualityTest, NearDuplicateContactsDoNotFailTheHull) {
  const double c[5][6] = {
      {-0.011379105324292735, 0.057706692153284438, 0.29619001829278729, 0.94825877702439454,
       -1.0176157694274934e-09, 0.31749849101405136},
      {-0.0093252213429439318, 0.092447500618662526, 0.14615152818919974, 0.77710177857866103,
       0.62937494844478969, 0.0},
      {0.0048059766398787767, 0.10122028739820578, 0.31092764783485993, -0.40049805332323141,
       -0.10169061651714745, -0.91063731957166383},
      {0.0048059766403580452, 0.10122028739647118, 0.31092764815535323, -0.4004980533631704,
       -0.10169061637259764, -0.91063731957024063},
      {-0.0043264260560692963, 0.11119294588485823, 0.27996708936786718, 0.36053550467244139,
       -0.93274549040485211, 0.0}};
  std::vector<GraspContact> contacts(5);
  for (int i = 0; i < 5; ++i) {
    contacts[i].p_OC = Vector3d(c[i][0], c[i][1], c[i][2]);
    contacts[i].n_O = Vector3d(c[i][3], c[i][4], c[i][5]);
  }
  const GraspQualityOptions options;
  const GraspQuality r = EvaluateGraspQuality(contacts, options);
  ASSERT_NE(r.status, GraspQualityStatus::kHullFailed) << r.message;
  // The same wrenches less the fourth contact's (its cone's edges are the first eight columns
  // after the third contact's).
  double lambda = 0.0;
  const Matrix6X W = PrimitiveWrenches(contacts, options, &lambda);
  const int per_contact = static_cast<int>(W.cols()) / 5;
  Matrix6X without(6, W.cols() - per_contact);
  without << W.leftCols(3 * per_contact), W.rightCols(per_contact);
  const GraspQuality exact = EvaluateWrenchHull(without, options);
  ASSERT_NE(exact.status, GraspQualityStatus::kHullFailed) << exact.message;
  EXPECT_EQ(r.status, exact.status) << r.message << " vs " << exact.message;
  EXPECT_NEAR(r.quality, exact.quality, 1e-9);
  EXPECT_GT(std::abs(r.quality), 1e-3);  // a verdict well clear of the joggle
}

// A soft-pad grasp of the basket's handle (four contacts, torsional friction 5 mm) on which the
// unmerged hull stops with a precision error (QH6115): the hull of the joggled wrenches is
// taken, and its ε is that of qhull's merged hull of the wrenches as given (0.025276413469651884,
// measured with qhull "Qs" before the hull went unmerged) to the joggle.
TEST(GraspQualityTest, HullsTheUnmergedHullCannotBuildAreJoggled) {
  const double c[4][6] = {
      {-0.0094820175166685696, 0.092645318238455843, 0.23119810453610298, 0.79016812638904776,
       0.61289014679534681, 1.6930901125533637e-15},
      {0.011455851021271099, 0.096427399073722081, 0.21316680136230004, -0.95465425177259156,
       0.29771674385649421, 0.0},
      {0.00023060904653388851, 0.11199778393986393, 0.24363207261883041, -0.019217420544490712,
       -0.99981532832199382, -1.4298725564864583e-15},
      {0.001500710865924994, 0.088094208682456487, 0.18010825928777829, -0.12505923882708284,
       0.99214927646195994, 0.0}};
  std::vector<GraspContact> contacts(4);
  for (int i = 0; i < 4; ++i) {
    contacts[i].p_OC = Vector3d(c[i][0], c[i][1], c[i][2]);
    contacts[i].n_O = Vector3d(c[i][3], c[i][4], c[i][5]);
  }
  GraspQualityOptions options;
  options.torsional_friction_m = 0.005;
  const GraspQuality r = EvaluateGraspQuality(contacts, options);
  ASSERT_EQ(r.status, GraspQualityStatus::kForceClosure) << r.message;
  EXPECT_TRUE(r.joggled) << r.message;
  EXPECT_NE(r.message.find("joggled"), std::string::npos) << r.message;
  EXPECT_NEAR(r.epsilon, 0.025276413469651884, 1e-9);
}

}  // namespace
}  // namespace fg::planning
