#pragma once
// Shared helpers for the models tests: seeded random configurations and central differences.

#include <Eigen/Core>
#include <cstdlib>
#include <functional>
#include <random>
#include <string>

#include "fg/models/kinematic_model.h"

namespace fg::testing {

/// Seed and count of randomized tests, overridable for soak runs (FG_TEST_SEED, FG_TEST_COUNT).
inline unsigned TestSeed() {
  const char* s = std::getenv("FG_TEST_SEED");
  return s ? static_cast<unsigned>(std::strtoul(s, nullptr, 10)) : 20081201u;
}
inline int TestCount(int fallback) {
  const char* s = std::getenv("FG_TEST_COUNT");
  return s ? std::atoi(s) : fallback;
}

/// A configuration inside the joint limits (with a margin), floating base within ±0.5 m and
/// ±0.6 rad so the roll-pitch-yaw base stays away from its pitch singularity.
inline Eigen::VectorXd RandomConfiguration(const models::KinematicModel& model,
                                           std::mt19937* rng) {
  Eigen::VectorXd q(model.num_dofs());
  for (int i = 0; i < model.num_dofs(); ++i) {
    const models::Dof& d = model.dof(i);
    double lo = -0.6, hi = 0.6;
    if (d.limited) {
      const double margin = 0.05 * (d.upper - d.lower);
      lo = d.lower + margin;
      hi = d.upper - margin;
    }
    q[i] = std::uniform_real_distribution<double>(lo, hi)(*rng);
  }
  return q;
}

/// Central-difference Jacobian of f at q; `diff` takes f(q+h) and f(q−h) to their difference.
inline Eigen::MatrixXd NumericalJacobian(
    const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f, const Eigen::VectorXd& q,
    double h,
    const std::function<Eigen::VectorXd(const Eigen::VectorXd&, const Eigen::VectorXd&)>& diff =
        nullptr) {
  const Eigen::VectorXd f0 = f(q);
  Eigen::MatrixXd J(f0.size(), q.size());
  for (int j = 0; j < q.size(); ++j) {
    Eigen::VectorXd qp = q, qm = q;
    qp[j] += h;
    qm[j] -= h;
    const Eigen::VectorXd fp = f(qp), fm = f(qm);
    J.col(j) = (diff ? diff(fp, fm) : Eigen::VectorXd(fp - fm)) / (2.0 * h);
  }
  return J;
}


}  // namespace fg::testing
