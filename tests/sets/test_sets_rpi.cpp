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

namespace {

/// GLPK behind the plain core::LpSolver interface: templateRpi then solves every objective of
/// every iteration (maximizeRows), with no bounded row maxima and no multipliers.
class PlainGlpkRpi final : public core::LpSolver {
 public:
  core::LpResult maximize(const Eigen::VectorXd& c, const Eigen::MatrixXd& A, const Eigen::VectorXd& b) override {
    return glpk_.maximize(c, A, b);
  }
  [[nodiscard]] std::string name() const override { return "glpk (plain)"; }

 private:
  design::GlpkLpSolver glpk_;
};

}  // namespace

// The bounded row maxima of the fixed-point iteration (decision 154: objectives whose cached-basis
// bound is below the row's best are not solved) against solving every objective: two nodes with
// four contractive loops each in 3-D and 46 template rows (368 objectives per iteration, most of
// them skipped after the first); the iteration settles before iteration 9, so both runs take the
// same path and must give the same offsets.
TEST(SetsRpi, BoundedRowMaximaGiveTheSameFixedPointAsEveryObjective) {
  std::mt19937 rng(41);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<std::vector<Eigen::MatrixXd>> loops(2);
  for (auto& node : loops)
    for (int v = 0; v < 4; ++v) {
      Eigen::MatrixXd M(3, 3);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) M(i, j) = g(rng);
      node.push_back(0.3 * M / M.operatorNorm());
    }
  std::vector<Eigen::VectorXd> extra;
  for (int k = 0; k < 20; ++k) extra.push_back(Eigen::Vector3d(g(rng), g(rng), g(rng)));
  const Eigen::MatrixXd T = design::templateDirections(3, {}, {}, extra);
  ASSERT_EQ(T.rows(), 46);
  std::vector<Eigen::VectorXd> w(2, Eigen::VectorXd(T.rows()));
  const core::Box W0 = core::Box::symmetric(Eigen::Vector3d(0.1, 0.2, 0.05));
  const core::Box W1 = core::Box::symmetric(Eigen::Vector3d(0.15, 0.1, 0.1));
  for (Eigen::Index j = 0; j < T.rows(); ++j) {
    w[0][j] = W0.support(T.row(j).transpose());
    w[1][j] = W1.support(T.row(j).transpose());
  }
  design::GlpkLpSolver glpk;
  PlainGlpkRpi plain;
  const design::RpiResult a = design::templateRpi(T, loops, w, 200, 0.05, glpk);
  const design::RpiResult b = design::templateRpi(T, loops, w, 200, 0.05, plain);
  ASSERT_EQ(a.method, "fixed-point iteration with certified inflation");
  ASSERT_LT(a.iterations, 9);  // settled before the policy iteration: the same path in both runs
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_TRUE(a.certified);
  ASSERT_EQ(a.set.rows(), b.set.rows());
  for (Eigen::Index j = 0; j < a.set.rows(); ++j) EXPECT_NEAR(a.set.h[j], b.set.h[j], 1e-9 * (1.0 + std::abs(b.set.h[j]))) << j;
  EXPECT_NEAR(a.tau, b.tau, 1e-9);
}
