// RPI sets: Raković et al. 2005 regression, template RPI certified and checked against the
// minimal RPI inner bound and a Monte-Carlo simulation.
#include <gtest/gtest.h>

#include <random>

#include "matrix_compare.hpp"
#include "sets_test_util.hpp"
#include "tubewalk/design/lp_glpk.hpp"
#include "tubewalk/design/tube_sets.hpp"

using namespace tubewalk;

namespace {

Eigen::MatrixXd rakovicPhi() {
  Eigen::MatrixXd A(2, 2), B(2, 1), K(1, 2);
  A << 1, 1, 0, 1;
  B << 1, 1;
  K << 1.17, 1.03;
  return A - B * K;
}

}  // namespace

TEST(SetsRpi, RakovicRegression) {
  design::GlpkLpSolver lp;
  const core::HPolytope W = core::HPolytope::fromBox(core::Box::symmetric(Eigen::Vector2d(1, 1)));
  const design::RakovicResult r = design::rakovicRpi(rakovicPhi(), W, 5e-5, lp);
  ASSERT_TRUE(r.converged);
  EXPECT_EQ(r.s, 10);
  EXPECT_NEAR(r.alpha, 1.919e-5, 1e-8);
  EXPECT_NEAR(r.support(Eigen::Vector2d(1, 0), lp), 1.29872, 1e-4);
  EXPECT_NEAR(r.support(Eigen::Vector2d(0, 1), lp), 2.59743, 1e-4);
}

TEST(SetsRpi, TemplateRpiIsCertifiedAndContainsTheMinimalRpiInnerBound) {
  design::GlpkLpSolver lp;
  const Eigen::MatrixXd Phi = rakovicPhi();
  const core::Box Wb = core::Box::symmetric(Eigen::Vector2d(1, 1));
  const Eigen::MatrixXd K = (Eigen::MatrixXd(1, 2) << 1.17, 1.03).finished();
  const Eigen::MatrixXd T = design::templateDirections(2, {K}, {}, {Eigen::Vector2d(1, 1), Eigen::Vector2d(1, -1)});
  std::vector<Eigen::VectorXd> w(1, Eigen::VectorXd(T.rows()));
  for (Eigen::Index j = 0; j < T.rows(); ++j) w[0][j] = Wb.support(T.row(j).transpose());
  const design::RpiResult r = design::templateRpi(T, {{Phi}}, w, 200, 0.01, lp);
  ASSERT_TRUE(r.certified) << r.message;
  EXPECT_LE(r.worst_violation, 0.0);
  EXPECT_LE(r.mu, 0.0102);
  // Every RPI set contains the minimal one, which contains ⊕_{k<s} Φ^k W.
  const core::HPolytope Wp = core::HPolytope::fromBox(Wb);
  const design::RakovicResult rk = design::rakovicRpi(Phi, Wp, 5e-5, lp);
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int k = 0; k < 20; ++k) {
    const Eigen::Vector2d d(g(rng), g(rng));
    const double inner = rk.support(d, lp) * (1.0 - rk.alpha);
    EXPECT_GE(r.set.support(d, lp).value, inner - 1e-9);
  }
  // Monte-Carlo: e⁺ = Φ e + w from random points of the set stays in it.
  const core::Box bb = r.set.boundingBox(lp);
  for (int k = 0; k < 10000; ++k) {
    const Eigen::VectorXd e = test::samplePolytope(r.set, bb, rng);
    const Eigen::VectorXd ep = Phi * e + test::sampleBox(Wb, rng);
    ASSERT_TRUE(r.set.contains(ep, 1e-12)) << "sample " << k;
  }
}

TEST(SetsRpi, CheckDetectsANonInvariantSet) {
  design::GlpkLpSolver lp;
  const Eigen::MatrixXd Phi = rakovicPhi();
  const core::Box Wb = core::Box::symmetric(Eigen::Vector2d(1, 1));
  const core::HPolytope S = core::HPolytope::fromBox(core::Box::symmetric(Eigen::Vector2d(1.2, 1.2)));
  std::vector<Eigen::VectorXd> w(1, Eigen::VectorXd(S.rows()));
  for (Eigen::Index j = 0; j < S.rows(); ++j) w[0][j] = Wb.support(S.H.row(j).transpose());
  EXPECT_GT(design::rpiViolation(S, {{Phi}}, w, lp), 0.1);
}

TEST(SetsRpi, SwitchedLdiTemplateRpiHoldsUnderRandomSwitching) {
  // Two nodes with two vertices each; the common tube must hold whatever node follows.
  design::GlpkLpSolver lp;
  const test::TwoNodeTube t = test::makeTwoNodeTube(lp);  // fails the test when the tube is not certified
  const auto& loops = t.loops;
  const auto& W = t.W;
  const core::HPolytope& Z = t.Z;
  ASSERT_GT(Z.rows(), 0);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const core::Box bb = Z.boundingBox(lp);
  for (int k = 0; k < 10000; ++k) {
    const Eigen::VectorXd e = test::samplePolytope(Z, bb, rng);
    const int i = uni(rng) < 0.5 ? 0 : 1;
    const double lam = uni(rng);
    const Eigen::MatrixXd Phi = lam * loops[i][0] + (1 - lam) * loops[i][1];
    ASSERT_TRUE(Z.contains(Phi * e + test::sampleBox(W[i], rng), 1e-12));
  }
}
