// Maximal admissible invariant sets: row growing against brute-force enumeration of vertex
// products, the graph variant against random walks.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sets_test_util.hpp"
#include "tubewalk/design/lp_glpk.hpp"
#include "tubewalk/design/redundancy.hpp"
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
  // Most LPs of the growth come from the warm primal simplex (decision 108); the brute-force
  // comparison below checks the values they gave.
  EXPECT_GT(r.warm_lps, r.lps / 2) << r.warm_lps << " of " << r.lps;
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

TEST(SetsMoas, LpBudgetEndsTheGrowthAndItsWorkIsCounted) {
  design::GlpkLpSolver lp;
  const TwoVertexLdi l = makeLdi();
  design::MoasOptions opt;
  opt.redundancy_tol = 1e-11;
  // The unbounded run converges (RowGrowingEqualsBruteForceDepth12); the same growth with a budget
  // of 10 LPs must stop with the budget's message, not converge and not run on.
  opt.max_lps = 10;
  const design::MoasResult r = design::graphMoas({l.C}, {{l.Phi1, l.Phi2}}, {{0}}, opt, lp);
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.message.find("LP budget of 10"), std::string::npos) << r.message;
  opt.max_lps = 1'000'000;
  const design::MoasResult full = design::graphMoas({l.C}, {{l.Phi1, l.Phi2}}, {{0}}, opt, lp);
  EXPECT_TRUE(full.converged) << full.message;
}

TEST(SetsMoas, RowCapStopsARoundThatAddsManyRows) {
  // Sixteen rotations by different angles in one node: the first round alone proposes 16 preimages
  // of each of the 8 rows of the octagon, far beyond a cap of 12; the growth must stop in that
  // round with the cap's message.
  design::GlpkLpSolver lp;
  std::vector<Eigen::MatrixXd> loops;
  for (int k = 0; k < 16; ++k) {
    const double a = 0.05 + 0.37 * k;
    Eigen::MatrixXd R(2, 2);
    R << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
    loops.push_back(0.999 * R);
  }
  Eigen::MatrixXd H(8, 2);
  Eigen::VectorXd h = Eigen::VectorXd::Ones(8);
  for (int r = 0; r < 8; ++r) H.row(r) << std::cos(r * M_PI / 4.0), std::sin(r * M_PI / 4.0);
  design::MoasOptions opt;
  opt.row_cap = 12;
  const design::MoasResult r = design::graphMoas({core::HPolytope(H, h)}, {loops}, {{0}}, opt, lp);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.rounds, 1);
  EXPECT_NE(r.message.find("row cap 12 reached at node index 0"), std::string::npos) << r.message;
}

using test::makeTwoNodeTube;
using test::TwoNodeTube;

TEST(SetsMoas, ScaledTubeTerminalSetsFitAndHoldAlongWalksForEveryVertexLoop) {
  design::GlpkLpSolver lp;
  const TwoNodeTube t = makeTwoNodeTube(lp);
  // Node 0 → {0, 1}, node 1 → {1}: node 1's tighter constraints bound α_0 too; α_1 only its own.
  const core::HPolytope C0 = core::HPolytope::fromBox(core::Box::symmetric(Eigen::Vector2d(0.05, 0.1)));
  const core::HPolytope C1 = core::HPolytope::fromBox(core::Box::symmetric(Eigen::Vector2d(0.02, 0.2)));
  const std::vector<std::vector<int>> succ = {{0, 1}, {1}};
  std::vector<double> alpha;
  const design::MoasResult r = design::scaledTubeTerminalSets(t.Z, {C0, C1}, t.loops, succ, lp, &alpha);
  ASSERT_TRUE(r.converged && r.invariant) << r.message;
  ASSERT_EQ(alpha.size(), 2u);
  const core::Box bz = t.Z.boundingBox(lp);
  const double fit0 = std::min(0.05 / bz.upper[0], 0.1 / bz.upper[1]);
  const double fit1 = std::min(0.02 / bz.upper[0], 0.2 / bz.upper[1]);
  // α = (1 − 10⁻⁵) × the largest fitting scale (decision 51): strictly inside, within 2·10⁻⁵ of it.
  EXPECT_LT(alpha[1], fit1);
  EXPECT_NEAR(alpha[1], fit1, 2e-5 * fit1);
  EXPECT_LT(alpha[0], std::min(fit0, fit1));
  EXPECT_NEAR(alpha[0], std::min(fit0, fit1), 2e-5 * fit0);
  // Admissible: each set in its node's constraints.
  for (std::size_t i = 0; i < 2; ++i) {
    const core::Box b = r.sets[i].boundingBox(lp);
    const core::Box c = (i == 0 ? C0 : C1).boundingBox(lp);
    for (Eigen::Index j = 0; j < 2; ++j) {
      EXPECT_LE(b.upper[j], c.upper[j] + 1e-12);
      EXPECT_GE(b.lower[j], c.lower[j] - 1e-12);
    }
  }
  // Invariant along random walks for random convex combinations of the vertex loops (not only
  // the nominal loop), independently of the LP check.
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const core::Box bb0 = r.sets[0].boundingBox(lp);
  for (int k = 0; k < 2000; ++k) {
    Eigen::VectorXd x = test::samplePolytope(r.sets[0], bb0, rng);
    std::size_t node = 0;
    for (int s = 0; s < 30; ++s) {
      const double lam = uni(rng);
      x = (lam * t.loops[node][0] + (1 - lam) * t.loops[node][1]) * x;
      node = succ[node].size() == 2 && uni(rng) < 0.5 ? 1 : static_cast<std::size_t>(succ[node].front());
      ASSERT_TRUE(r.sets[node].contains(x, 1e-12)) << "walk " << k << " step " << s;
    }
  }
  // The LP check can fail: a set scaled past the invariance (a larger X(0) than X(1) with 0 → 1).
  std::vector<core::HPolytope> bad = r.sets;
  bad[0] = core::HPolytope(t.Z.H, 3.0 * alpha[0] * t.Z.h);
  EXPECT_GT(design::graphInvarianceViolation(bad, t.loops, succ, lp), 1e-6);
}

TEST(SetsMoas, ScaledTubeTerminalSetsReportAnEmptyFit) {
  design::GlpkLpSolver lp;
  const TwoNodeTube t = makeTwoNodeTube(lp);
  // A constraint that excludes the origin: no positive scale of Z fits.
  Eigen::MatrixXd H(1, 2);
  H << 1, 0;
  const core::HPolytope C(H, Eigen::VectorXd::Constant(1, -0.01));
  const design::MoasResult r = design::scaledTubeTerminalSets(t.Z, {C, C}, t.loops, {{0, 1}, {0, 1}}, lp);
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.message.find("no positive scale"), std::string::npos) << r.message;
}

TEST(SetsMoas, GraphVariantOnThreeSwitchedNodesMatchesTheCommonSet) {
  // A complete three-node graph whose nodes have the same constraints: the per-node sets must all
  // equal the maximal set common to the three loops (computed as one node with every loop).
  design::GlpkLpSolver lp;
  const TwoVertexLdi l = makeLdi();
  const std::vector<std::vector<Eigen::MatrixXd>> loops = {{l.Phi1}, {l.Phi2}, {0.5 * (l.Phi1 + l.Phi2)}};
  const std::vector<std::vector<int>> succ = {{0, 1, 2}, {0, 1, 2}, {0, 1, 2}};
  const design::MoasResult g = design::graphMoas({l.C, l.C, l.C}, loops, succ, design::MoasOptions{}, lp);
  ASSERT_TRUE(g.converged && g.invariant) << g.message;
  const design::MoasResult one =
      design::graphMoas({l.C}, {{l.Phi1, l.Phi2, 0.5 * (l.Phi1 + l.Phi2)}}, {{0}}, design::MoasOptions{}, lp);
  ASSERT_TRUE(one.converged && one.invariant) << one.message;
  // X(i) = C ∩ Φ_i⁻¹(∩_j X(j)) ⊇ the common set; and the intersection of the X(i) equals it.
  std::mt19937 rng(4);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (int k = 0; k < 30; ++k) {
    const Eigen::Vector2d d(gauss(rng), gauss(rng));
    const core::LpResult c = one.sets[0].support(d, lp);
    ASSERT_TRUE(c.optimal());
    Eigen::MatrixXd H(g.sets[0].rows() + g.sets[1].rows() + g.sets[2].rows(), 2);
    Eigen::VectorXd h(H.rows());
    H << g.sets[0].H, g.sets[1].H, g.sets[2].H;
    h << g.sets[0].h, g.sets[1].h, g.sets[2].h;
    const core::LpResult all = core::HPolytope(H, h).support(d, lp);
    ASSERT_TRUE(all.optimal());
    EXPECT_NEAR(all.value, c.value, 1e-8) << "direction " << k;
    for (std::size_t i = 0; i < 3; ++i) {
      const core::LpResult gi = g.sets[i].support(d, lp);
      ASSERT_TRUE(gi.optimal());
      EXPECT_GE(gi.value, c.value - 1e-8);
    }
  }
}

TEST(SetsMoas, EmptyConstraintSetIsReportedAsEmpty) {
  // Node 1's constraints contain 0ᵀx ≤ −1: its set is empty, and every set has the right size.
  design::GlpkLpSolver lp;
  const TwoVertexLdi l = makeLdi();
  Eigen::MatrixXd H(l.C.rows() + 1, 2);
  Eigen::VectorXd h(l.C.rows() + 1);
  H << l.C.H, 0, 0;
  h << l.C.h, -1.0;
  const design::MoasResult r =
      design::graphMoas({l.C, core::HPolytope(H, h)}, {{l.Phi1}, {l.Phi2}}, {{0, 1}, {1}}, design::MoasOptions{}, lp);
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.message.find("empty"), std::string::npos) << r.message;
  ASSERT_EQ(r.sets.size(), 2u);
  EXPECT_EQ(r.sets[1].dim(), 2);
  EXPECT_FALSE(r.sets[1].contains(Eigen::Vector2d::Zero(), 1e-12));
}

// certainlyIrredundantRows (decision 153), the early stop of the growth's prune: every flagged row
// must be irredundant by LP (max of its normal over the other rows, itself relaxed, above its
// bound + tol), the facets of a regular polygon are all found, and implied rows never are.
TEST(SetsRedundancy, FlaggedRowsAreIrredundantByLp) {
  design::GlpkLpSolver lp;
  std::mt19937 rng(31);
  std::normal_distribution<double> g(0.0, 1.0);
  const double tol = 1e-9;
  auto irredundantByLp = [&](const core::HPolytope& S, Eigen::Index k) {
    Eigen::VectorXd h = S.h;
    h[k] += 1.0;
    const core::LpResult r = lp.maximize(S.H.row(k).transpose(), S.H, h);
    return r.optimal() && r.value > S.h[k] + tol;
  };
  // 20-gon of facets at distance 1, then 10 implied rows (1.5 times the support in their direction).
  Eigen::MatrixXd H(30, 2);
  Eigen::VectorXd h(30);
  for (int r = 0; r < 20; ++r) {
    H.row(r) << std::cos(r * M_PI / 10.0), std::sin(r * M_PI / 10.0);
    h[r] = 1.0;
  }
  const core::HPolytope P20(H.topRows(20), h.head(20));
  for (int r = 20; r < 30; ++r) {
    Eigen::Vector2d u(g(rng), g(rng));
    u.normalize();
    H.row(r) = u.transpose();
    h[r] = 1.5 * P20.support(u, lp).value;
  }
  const core::HPolytope S(H, h);
  const std::vector<char> flags = design::certainlyIrredundantRows(S, {}, tol);
  ASSERT_EQ(flags.size(), 30u);
  for (int r = 0; r < 20; ++r) EXPECT_EQ(flags[static_cast<std::size_t>(r)], 1) << r;
  for (int r = 20; r < 30; ++r) EXPECT_EQ(flags[static_cast<std::size_t>(r)], 0) << r;
  // Random thin 4-D polytopes with random extra rays: no false flag, and some true ones.
  int flagged = 0;
  for (int t = 0; t < 20; ++t) {
    Eigen::MatrixXd A(60, 4);
    Eigen::VectorXd b(60);
    const Eigen::Vector4d scale(1.0, 0.1, 3.0, 0.02);
    for (int r = 0; r < 60; ++r) {
      Eigen::Vector4d u(g(rng), g(rng), g(rng), g(rng));
      u = u.cwiseQuotient(scale).normalized();
      A.row(r) = u.transpose();
      b[r] = 0.5 + std::abs(g(rng));
    }
    const core::HPolytope Q(A, b);
    std::vector<Eigen::VectorXd> dirs;
    for (int k = 0; k < 40; ++k) dirs.push_back(Eigen::Vector4d(g(rng), g(rng), g(rng), g(rng)).cwiseProduct(scale));
    const std::vector<char> f = design::certainlyIrredundantRows(Q, dirs, tol);
    for (Eigen::Index r = 0; r < Q.rows(); ++r)
      if (f[static_cast<std::size_t>(r)] != 0) {
        ++flagged;
        EXPECT_TRUE(irredundantByLp(Q, r)) << "polytope " << t << " row " << r;
      }
  }
  EXPECT_GT(flagged, 100);
  // 0 not strictly inside: nothing is claimed.
  Eigen::VectorXd h0 = h;
  h0[3] = 0.0;
  for (char c : design::certainlyIrredundantRows(core::HPolytope(H, h0), {}, tol)) EXPECT_EQ(c, 0);
}
