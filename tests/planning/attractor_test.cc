// Attractor dynamics (A.3–A.5): the reference interpolation, critical damping of the default
// gains, and the joint attractor that closes the fingers.

#include "fg/planning/attractor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "fg/models/error.h"

namespace fg::planning {
namespace {

TEST(AttractorTest, ReferenceInterpolatesBetweenAttractors) {
  // K = 4 over T = 100: segments of 25 steps; column 0 is the start.
  Eigen::MatrixXd X(1, 5);
  X << 0.0, 1.0, 2.0, 4.0, 8.0;
  Eigen::VectorXd r(1);
  Reference(X, 0, 100, r);
  EXPECT_DOUBLE_EQ(r[0], 0.0);
  Reference(X, 10, 100, r);
  EXPECT_DOUBLE_EQ(r[0], 0.4);  // k = 0, τ = 10/25
  Reference(X, 25, 100, r);
  EXPECT_DOUBLE_EQ(r[0], 1.0);  // k = 1, τ = 0
  Reference(X, 60, 100, r);
  EXPECT_DOUBLE_EQ(r[0], 2.0 + 0.4 * 2.0);  // k = 2, τ = 10/25
  Reference(X, 100, 100, r);
  EXPECT_DOUBLE_EQ(r[0], 8.0);  // the end holds the last attractor
  const ReferenceWeights w = ReferenceAt(60, 100, 4);
  EXPECT_EQ(w.k, 2);
  EXPECT_DOUBLE_EQ(w.w0 + w.w1, 1.0);
}

TEST(AttractorTest, DefaultGainsAreCriticallyDampedAndSettle) {
  const AttractorOptions o;
  std::string why;
  ASSERT_TRUE(o.IsValid(&why)) << why;
  // Double pole: (1 − a + b)² = 4 b.
  EXPECT_NEAR((1.0 - o.a + o.b) * (1.0 - o.a + o.b), 4.0 * o.b, 1e-12);
  // A step of the reference: no overshoot, within 1 % after 0.5 s.
  double x = 0.0, x_prev = 0.0, peak = 0.0;
  const int steps = static_cast<int>(0.5 / o.dt_s);
  for (int t = 0; t < steps; ++t) {
    const double next = x + o.a * (1.0 - x) + o.b * (x - x_prev);
    x_prev = x;
    x = next;
    peak = std::max(peak, x);
  }
  EXPECT_LE(peak, 1.0 + 1e-12);
  EXPECT_GT(x, 0.99);
}

// Coarsened(): every factor-th sample of the fine dynamics obeys the coarse recursion, for a
// reference held constant, whatever the damping (double, real or complex poles). (Started at
// rest instead of from the fine path's first two samples, the coarse path runs a little ahead
// at first: see attractor.h.)
TEST(AttractorTest, CoarsenedDynamicsSampleTheFineOnes) {
  for (const double b : {0.7225, 0.5, 0.9}) {
    for (const double a : {(1.0 - std::sqrt(b)) * (1.0 - std::sqrt(b)), 0.02, 0.3}) {
      AttractorOptions fine;
      fine.a = a;
      fine.b = b;
      ASSERT_TRUE(fine.IsValid(nullptr));
      for (const int factor : {1, 2, 4, 7}) {
        const AttractorOptions coarse = Coarsened(fine, factor);
        EXPECT_DOUBLE_EQ(coarse.dt_s, fine.dt_s * factor);
        // Strongly oscillating gains sampled coarsely need a > 1, outside the valid range (the
        // planner then plans fine only); the default gains stay valid.
        if (b == 0.7225 && a < 0.1) {
          ASSERT_TRUE(coarse.IsValid(nullptr)) << factor;
        }
        if (!coarse.IsValid(nullptr)) continue;
        // From rest at 0 toward 1; the coarse state starts from the fine one's samples.
        double x = 0.0, x_prev = 0.0;
        std::vector<double> fine_path{0.0};
        for (int t = 0; t < 40 * factor; ++t) {
          const double next = x + a * (1.0 - x) + b * (x - x_prev);
          x_prev = x;
          x = next;
          fine_path.push_back(x);
        }
        // The coarse recursion needs two samples: x_0 and x_{factor} of the fine path.
        double y_prev = fine_path[0], y = fine_path[static_cast<size_t>(factor)];
        for (int k = 2; k <= 40; ++k) {
          const double next = y + coarse.a * (1.0 - y) + coarse.b * (y - y_prev);
          y_prev = y;
          y = next;
          EXPECT_NEAR(y, fine_path[static_cast<size_t>(k * factor)], 1e-12)
              << "a " << a << " b " << b << " factor " << factor << " step " << k;
        }
      }
    }
  }
}

TEST(AttractorTest, InvalidOptionsAreNamed) {
  AttractorOptions o;
  o.b = 1.0;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("b"), std::string::npos);
  o = AttractorOptions{};
  o.duration_s = 0.05;  // 5 steps for 12 attractors
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("attractors"), std::string::npos);
}

TEST(AttractorTest, LinearInitializationSpansStartToGoal) {
  const Eigen::MatrixXd X = LinearAttractors(Eigen::Vector2d(0, 1), Eigen::Vector2d(4, -3), 4);
  ASSERT_EQ(X.cols(), 5);
  EXPECT_TRUE(X.col(0).isApprox(Eigen::Vector2d(0, 1)));
  EXPECT_TRUE(X.col(2).isApprox(Eigen::Vector2d(2, -1)));
  EXPECT_TRUE(X.col(4).isApprox(Eigen::Vector2d(4, -3)));
  EXPECT_THROW(LinearAttractors(Eigen::Vector2d(0, 1), Eigen::Vector3d::Zero(), 4), InputError);
}

TEST(AttractorTest, JointAttractorClosesAndHolds) {
  const AttractorOptions o;
  JointAttractor fingers({1, 3}, o.a, o.b);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(4);
  fingers.Reset(q);
  fingers.SetGoal(Eigen::Vector2d(1.2, 0.6));
  for (int t = 0; t < 60; ++t) fingers.Step(q);
  EXPECT_NEAR(q[1], 1.2, 1e-3);
  EXPECT_NEAR(q[3], 0.6, 1e-3);
  EXPECT_EQ(q[0], 0.0);  // other coordinates untouched
  // Contact: hold where it is.
  q[1] = 0.8;
  fingers.Hold(q);
  for (int t = 0; t < 10; ++t) fingers.Step(q);
  EXPECT_DOUBLE_EQ(q[1], 0.8);
  EXPECT_THROW(fingers.SetGoal(Eigen::Vector3d::Zero()), InputError);
  EXPECT_THROW(JointAttractor({0}, 0.0, 0.5), InputError);
  JointAttractor bad({7}, o.a, o.b);
  EXPECT_THROW(bad.Reset(q), InputError);
}

}  // namespace
}  // namespace fg::planning
