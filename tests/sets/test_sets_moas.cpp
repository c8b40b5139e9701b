// Maximal admissible invariant sets: row growing against brute-force enumeration of vertex
// products, the graph variant against random walks.
#include <gtest/gtest.h>

#include <random>

#include "sets_test_util.hpp"
#include "tubewalk/design/lp_glpk.hpp"
#include "tubewalk/design/tube_sets.hpp"

using namespace tubewalk;

namespace {

struct TwoVertexLdi {
  Eigen::MatrixXd Phi1, Phi2;
  core::HPolytope C;  // |x_i| ≤ 1, |K x| ≤ 0.5
};

TwoVertexLdi makeLdi() {
  Eigen::MatrixXd A1(2, 2), A2(2, 2), B(2, 1);
  A1 << 1, 0.2, 0, 1;
  A2 << 1, 0.25, -0.1, 1;
  B << 0.02, 0.2;
  const Eigen::MatrixXd K = test::dlqr(A1, B, Eigen::Matrix2d::Identity(), 0.1 * Eigen::MatrixXd::Identity(1, 1));
  TwoVertexLdi l;
  l.Phi1 = A1 - B * K;
  l.Phi2 = A2 - B * K;
  Eigen::MatrixXd H(6, 2);
  H << 1, 0, -1, 0, 0, 1, 0, -1, K, -K;
  Eigen::VectorXd h(6);
  h << 1, 1, 1, 1, 0.5, 0.5;
  l.C = core::HPolytope(H, h);
  return l;
}

}  // namespace

TEST(SetsMoas, RowGrowingEqualsBruteForceDepth12) {
  design::GlpkLpSolver lp;
  const TwoVertexLdi l = makeLdi();
  design::MoasOptions opt;
  opt.redundancy_tol = 1e-11;
  const design::MoasResult r = design::graphMoas({l.C}, {{l.Phi1, l.Phi2}}, {{0}}, opt, lp);
  ASSERT_TRUE(r.converged) << r.message;
  ASSERT_TRUE(r.invariant) << r.message;
  ASSERT_LE(r.rounds, 13) << "determinedness index above the brute-force depth";
  // Brute force: rows F Φ_w for every word w of length ≤ 12.
  std::vector<Eigen::MatrixXd> level = {Eigen::Matrix2d::Identity()};
  std::vector<Eigen::MatrixXd> rowsH = {l.C.H};
  std::vector<Eigen::VectorXd> rowsh = {l.C.h};
  for (int d = 1; d <= 12; ++d) {
    std::vector<Eigen::MatrixXd> next;
    for (const auto& M : level) {
      next.push_back(l.Phi1 * M);
      next.push_back(l.Phi2 * M);
    }
    level = std::move(next);
    for (const auto& M : level) {
      rowsH.push_back(l.C.H * M);
      rowsh.push_back(l.C.h);
    }
  }
  Eigen::MatrixXd H(static_cast<Eigen::Index>(rowsH.size()) * 6, 2);
  Eigen::VectorXd h(H.rows());
  for (std::size_t k = 0; k < rowsH.size(); ++k) {
    H.middleRows(static_cast<Eigen::Index>(k) * 6, 6) = rowsH[k];
    h.segment(static_cast<Eigen::Index>(k) * 6, 6) = rowsh[k];
  }
  const core::HPolytope brute(H, h);
  std::mt19937 rng(2024);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int k = 0; k < 20; ++k) {
    const Eigen::Vector2d d(g(rng), g(rng));
    const core::LpResult a = r.sets[0].support(d, lp);
    const core::LpResult b = brute.support(d, lp);
    ASSERT_TRUE(a.optimal() && b.optimal());
    EXPECT_NEAR(a.value, b.value, 1e-9) << "direction " << k;
  }
  // The set is really smaller than the constraints (the test is not trivial).
  EXPECT_GT(r.sets[0].rows(), 4);
}

TEST(SetsMoas, GraphVariantHoldsAlongRandomWalks) {
  design::GlpkLpSolver lp;
  const TwoVertexLdi l = makeLdi();
  // Node 0: vertices {Φ1, Φ2}, successors {0, 1}; node 1: {1.05 Φ1}, successors {1, 0}.
  const std::vector<std::vector<Eigen::MatrixXd>> loops = {{l.Phi1, l.Phi2}, {1.05 * l.Phi1}};
  const std::vector<std::vector<int>> succ = {{0, 1}, {0, 1}};
  core::HPolytope C1 = l.C;
  C1.h *= 0.8;
  const design::MoasResult r = design::graphMoas({l.C, C1}, loops, succ, design::MoasOptions{}, lp);
  ASSERT_TRUE(r.converged && r.invariant) << r.message;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const core::Box bb0 = r.sets[0].boundingBox(lp);
  for (int k = 0; k < 2000; ++k) {
    Eigen::VectorXd x = test::samplePolytope(r.sets[0], bb0, rng);
    int node = 0;
    for (int t = 0; t < 20; ++t) {
      const int next = uni(rng) < 0.5 ? 0 : 1;
      Eigen::MatrixXd Phi = loops[static_cast<std::size_t>(node)][0];
      if (loops[static_cast<std::size_t>(node)].size() == 2) {
        const double lam = uni(rng);
        Phi = lam * loops[0][0] + (1 - lam) * loops[0][1];
      }
      x = Phi * x;
      node = next;
      ASSERT_TRUE(r.sets[static_cast<std::size_t>(node)].contains(x, 1e-9)) << "walk " << k << " step " << t;
      ASSERT_TRUE((node == 0 ? l.C : C1).contains(x, 1e-9));
    }
  }
}

TEST(SetsMoas, RowCapIsReportedNotCertified) {
  design::GlpkLpSolver lp;
  const TwoVertexLdi l = makeLdi();
  design::MoasOptions opt;
  opt.row_cap = 5;
  const design::MoasResult r = design::graphMoas({l.C}, {{l.Phi1, l.Phi2}}, {{0}}, opt, lp);
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.message.find("row cap"), std::string::npos);
}
