// GLPK backend: support functions against exact box values, statuses, batching, threads.
#include <glpk.h>
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <random>
#include <string>
#include <thread>

#include "matrix_compare.hpp"
#include "sets_test_util.hpp"
#include "tubewalk/design/lp_glpk.hpp"
#include "tubewalk/design/tube_sets.hpp"

using namespace tubewalk;

namespace {

/// Random batch-LP data: r rows of A (n columns, normalised), then K objectives, all standard
/// normal entries drawn in that order.
std::pair<Eigen::MatrixXd, Eigen::MatrixXd> randomBatchLp(std::mt19937& rng, int n, int r, int K) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd A(r, n);
  for (int i = 0; i < r; ++i) {
    for (int j = 0; j < n; ++j) A(i, j) = g(rng);
    A.row(i).normalize();
  }
  Eigen::MatrixXd C(K, n);
  for (int i = 0; i < K; ++i)
    for (int j = 0; j < n; ++j) C(i, j) = g(rng);
  return {A, C};
}

}  // namespace

TEST(SetsLp, BoxSupportMatchesExactValue) {
  design::GlpkLpSolver lp;
  std::mt19937 rng(1);
  std::normal_distribution<double> g(0.0, 1.0);
  const core::Box b(Eigen::Vector4d(-1, -2, 0.5, -3), Eigen::Vector4d(2, 1, 0.7, 3));
  const core::HPolytope P = core::HPolytope::fromBox(b);
  for (int k = 0; k < 50; ++k) {
    Eigen::VectorXd d(4);
    for (int i = 0; i < 4; ++i) d[i] = g(rng);
    const core::LpResult r = P.support(d, lp);
    ASSERT_TRUE(r.optimal());
    EXPECT_NEAR(r.value, b.support(d), 1e-10);
    EXPECT_TRUE(b.contains(r.x, 1e-9));
    EXPECT_NEAR(d.dot(r.x), r.value, 1e-9);
  }
}

TEST(SetsLp, StatusesInfeasibleAndUnbounded) {
  design::GlpkLpSolver lp;
  Eigen::MatrixXd A(2, 1);
  A << 1, -1;
  EXPECT_EQ(lp.maximize(Eigen::VectorXd::Ones(1), A, Eigen::Vector2d(-1, -1)).status, core::LpStatus::kInfeasible);
  Eigen::MatrixXd A1(1, 2);
  A1 << 1, 0;
  EXPECT_EQ(lp.maximize(Eigen::Vector2d(0, 1), A1, Eigen::VectorXd::Ones(1)).status, core::LpStatus::kUnbounded);
  const Eigen::VectorXd v = design::maximizeRows(lp, (Eigen::MatrixXd(2, 2) << 1, 0, 0, 1).finished(), A1,
                                                 Eigen::VectorXd::Ones(1));
  EXPECT_DOUBLE_EQ(v[0], 1.0);
  EXPECT_TRUE(std::isinf(v[1]) && v[1] > 0);
}

TEST(SetsLp, BatchEqualsSingleSolvesAndThreadsAgree) {
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  const int n = 6, r = 200;
  Eigen::MatrixXd A(r, n);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < n; ++j) A(i, j) = g(rng);
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(r);
  Eigen::MatrixXd C(40, n);
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < n; ++j) C(i, j) = g(rng);
  design::GlpkLpSolver lp;
  const Eigen::VectorXd batch = lp.maximizeBatch(C, A, b);
  for (int k = 0; k < 40; ++k) {
    const core::LpResult s = lp.maximize(C.row(k).transpose(), A, b);
    ASSERT_TRUE(s.optimal());
    EXPECT_NEAR(batch[k], s.value, 1e-9 * (1 + std::abs(s.value)));
    // KKT-free check: the maximiser is feasible and attains the value.
    EXPECT_LE((A * s.x - b).maxCoeff(), 1e-9);
  }
  Eigen::VectorXd t1, t2;
  // Each thread frees its GLPK environment at its end (LeakSanitizer reports it otherwise).
  std::thread a([&] {
    const design::GlpkThreadScope glpk;
    design::GlpkLpSolver l;
    t1 = l.maximizeBatch(C, A, b);
  });
  std::thread c([&] {
    const design::GlpkThreadScope glpk;
    design::GlpkLpSolver l;
    t2 = l.maximizeBatch(C, A, b);
  });
  a.join();
  c.join();
  EXPECT_TRUE(test::matricesNear(t1, batch, 1e-9));
  EXPECT_TRUE(test::matricesNear(t2, batch, 1e-9));
}

// GlpkThreadScope (decision 116) frees the environment it created and only that one:
// glp_free_env() returns 1 when the thread has no environment, 0 when it freed one.
TEST(SetsLp, ThreadScopeFreesOnlyTheEnvironmentItCreated) {
  const Eigen::Vector2d c(1.0, 1.0);
  const core::HPolytope P = core::HPolytope::fromBox(core::Box(Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, 2)));
  bool fresh_owner = false, nested_owner = true, solved = false;
  int after_scope = -1;
  std::thread fresh([&] {
    {
      const design::GlpkThreadScope outer;
      fresh_owner = outer.owner();
      {
        const design::GlpkThreadScope nested;
        nested_owner = nested.owner();
      }
      design::GlpkLpSolver lp;  // the nested scope's end left the outer environment alive
      const core::LpResult r = P.support(c, lp);
      solved = r.optimal() && std::abs(r.value - 3.0) < 1e-12;
    }
    after_scope = glp_free_env();
  });
  fresh.join();
  EXPECT_TRUE(fresh_owner);
  EXPECT_FALSE(nested_owner);
  EXPECT_TRUE(solved);
  EXPECT_EQ(after_scope, 1) << "the scope did not free the environment it created";

  bool late_owner = true;
  int after_late = -1;
  std::thread used([&] {
    design::GlpkLpSolver lp;
    (void)P.support(c, lp);  // the thread's environment exists before the scope
    {
      const design::GlpkThreadScope late;
      late_owner = late.owner();
    }
    after_late = glp_free_env();  // still there: freed here
  });
  used.join();
  EXPECT_FALSE(late_owner);
  EXPECT_EQ(after_late, 0) << "the scope freed an environment it did not create";
}

// The basis cache of maximizeBatch (decision 102): later calls with the same A and objectives but
// other right-hand sides answer from the cached bases by a small dual simplex; every value must
// equal an independent cold GLPK solve, every multiplier vector must certify its value
// (Aᵀλ = c, λ ≥ 0, λᵀb = value), and an infeasible right-hand side must still be reported.
// The warm path's steps run on fixed-size Eigen types for 2 ≤ n ≤ 8 and on dynamic ones otherwise
// (decision 181): both kinds are checked, n = 1 and 9 dynamic, 3 and 6 fixed.
TEST(SetsLp, WarmBasisCacheMatchesColdSolvesForNewRightHandSides) {
  for (const int n : {1, 3, 6, 9}) {
    SCOPED_TRACE("n = " + std::to_string(n));
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(0.6, 1.6);
    const int r = 120, K = 60;
    const auto lp_data = randomBatchLp(rng, n, r, K);  // no structured binding: clang-14 lambdas cannot capture one
    const Eigen::MatrixXd& A = lp_data.first;
    const Eigen::MatrixXd& C = lp_data.second;
    design::GlpkLpSolver lp;
    (void)lp.maximizeBatch(C, A, Eigen::VectorXd::Ones(r));
    long cached_before = lp.cachedSolves();
    for (int t = 0; t < 8; ++t) {
      Eigen::VectorXd b(r);
      for (int i = 0; i < r; ++i) b[i] = (t < 4 ? 1.0 : 3.0 * t) * u(rng);  // small and large changes of b
      Eigen::MatrixXd duals;
      const Eigen::VectorXd warm = lp.maximizeBatch(C, A, b, &duals);
      for (int k = 0; k < K; ++k) {
        design::GlpkLpSolver cold;
        const core::LpResult s = cold.maximize(C.row(k).transpose(), A, b);
        ASSERT_TRUE(s.optimal());
        EXPECT_NEAR(warm[k], s.value, 1e-9 * (1 + std::abs(s.value))) << "t " << t << " objective " << k;
        const Eigen::VectorXd lam = duals.row(k).transpose();
        EXPECT_TRUE((lam.array() >= 0.0).all());
        EXPECT_LE((A.transpose() * lam - C.row(k).transpose()).lpNorm<Eigen::Infinity>(), 1e-7);
        EXPECT_NEAR(lam.dot(b), s.value, 1e-7 * (1 + std::abs(s.value)));
      }
    }
    // The warm path answered most of those LPs (otherwise this test would not exercise it).
    EXPECT_GT(lp.cachedSolves() - cached_before, 8 * K / 2);
    // An empty polytope after the cache is warm: x_0 ≤ −1 and −x_0 ≤ −1 cannot both hold.
    Eigen::MatrixXd A2(r + 2, n);
    A2.topRows(r) = A;
    A2.row(r) = Eigen::VectorXd::Unit(n, 0).transpose();
    A2.row(r + 1) = -Eigen::VectorXd::Unit(n, 0).transpose();
    Eigen::VectorXd b2 = Eigen::VectorXd::Ones(r + 2);
    (void)lp.maximizeBatch(C, A2, b2);
    b2[r] = -1.0;
    b2[r + 1] = -1.0;
    const Eigen::VectorXd infeasible = lp.maximizeBatch(C, A2, b2);
    for (int k = 0; k < K; ++k) EXPECT_TRUE(std::isinf(infeasible[k]) && infeasible[k] < 0) << k;
  }
}

// Decision 158: seeded bases are a start only. Seeding a fresh solver with the optimal bases of
// another at an earlier b gives the cold values and valid multipliers at a new b, answers (almost)
// every LP on the warm path where the unseeded solver goes through GLPK, and bad seeds (wrong
// length, out-of-range rows, a singular basis) are ignored or refused by the warm path, not trusted.
// (Wrong list sizes are an invariant violation, TUBEWALK_DEMAND.)
TEST(SetsLp, SeededBasesAreOnlyAStart) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(0.6, 1.6);
  const int n = 6, r = 120, K = 60;
  const auto lp_data = randomBatchLp(rng, n, r, K);
  const Eigen::MatrixXd& A = lp_data.first;
  const Eigen::MatrixXd& C = lp_data.second;
  Eigen::VectorXd b0(r), b1(r);
  for (int i = 0; i < r; ++i) b0[i] = u(rng);
  for (int i = 0; i < r; ++i) b1[i] = b0[i] * (1.0 + 0.05 * (u(rng) - 1.1));  // a small change of b
  // The optimal bases at b0: the active rows of each objective's cold optimum.
  std::vector<std::vector<int>> bases(K);
  for (int k = 0; k < K; ++k) {
    design::GlpkLpSolver cold;
    const core::LpResult s = cold.maximize(C.row(k).transpose(), A, b0);
    ASSERT_TRUE(s.optimal());
    const Eigen::VectorXd slack = b0 - A * s.x;
    std::vector<std::pair<double, int>> order;
    for (int i = 0; i < r; ++i) order.emplace_back(slack[i], i);
    std::sort(order.begin(), order.end());
    for (int i = 0; i < n; ++i) bases[static_cast<std::size_t>(k)].push_back(order[static_cast<std::size_t>(i)].second);
  }
  auto bad = bases;
  bad[0] = {0, 1};                     // wrong length
  bad[1] = {0, 1, 2, 3, 4, r + 5};     // out of range
  bad[2] = {7, 7, 7, 7, 7, 7};         // singular
  for (const auto* seeds : {&bases, &bad}) {
    design::GlpkLpSolver seeded, plain;
    seeded.seedBases(A, C, *seeds);
    Eigen::MatrixXd duals;
    const Eigen::VectorXd got = seeded.maximizeBatch(C, A, b1, &duals);
    (void)plain.maximizeBatch(C, A, b1);
    for (int k = 0; k < K; ++k) {
      design::GlpkLpSolver cold;
      const core::LpResult s = cold.maximize(C.row(k).transpose(), A, b1);
      ASSERT_TRUE(s.optimal());
      EXPECT_NEAR(got[k], s.value, 1e-9 * (1 + std::abs(s.value))) << "objective " << k;
      const Eigen::VectorXd lam = duals.row(k).transpose();
      EXPECT_TRUE((lam.array() >= 0.0).all());
      EXPECT_LE((A.transpose() * lam - C.row(k).transpose()).lpNorm<Eigen::Infinity>(), 1e-7);
    }
    if (seeds == &bases) {
      EXPECT_GE(seeded.cachedSolves(), K - 2);               // the seeds answered nearly every LP warm
      EXPECT_GT(seeded.cachedSolves(), plain.cachedSolves());  // more than the neighbours' vertices do
    }
  }
}

// Decision 166: the compressed-row multipliers of maximizeBatch are exactly the non-zero entries
// of the dense matrix, row by row in ascending column order (what the RPI's sparse view of it
// held), on the GLPK path (first call) and the warm path (later right-hand sides), over several
// parallel blocks (K > 512), and empty rows for objectives that are not optimal.
TEST(SetsLp, SparseMultipliersAreTheDenseNonZeros) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(0.6, 1.6);
  const int n = 6, r = 90, K = 1100;
  const auto lp_data = randomBatchLp(rng, n, r, K);  // no structured binding: clang-14 lambdas cannot capture one
  const Eigen::MatrixXd& A = lp_data.first;
  const Eigen::MatrixXd& C = lp_data.second;
  design::GlpkLpSolver dense_lp, sparse_lp;  // the same calls on both: the same caches
  auto same = [&](const Eigen::MatrixXd& Ab, const Eigen::VectorXd& b, const char* what, long& nonzero) {
    nonzero = 0;
    Eigen::MatrixXd D;
    design::GlpkLpSolver::SparseDuals S;
    const Eigen::VectorXd vd = dense_lp.maximizeBatch(C, Ab, b, &D);
    const Eigen::VectorXd vs = sparse_lp.maximizeBatch(C, Ab, b, &S);
    ASSERT_EQ(S.rows, K);
    ASSERT_EQ(S.cols, Ab.rows());
    ASSERT_EQ(S.start.size(), static_cast<std::size_t>(K) + 1);
    ASSERT_EQ(S.index.size(), S.values.size());
    ASSERT_EQ(static_cast<std::size_t>(S.start.back()), S.values.size());
    for (int k = 0; k < K; ++k) {
      ASSERT_TRUE(vd[k] == vs[k] || (std::isnan(vd[k]) && std::isnan(vs[k]))) << what << " objective " << k;
      std::vector<std::pair<int, double>> want;
      for (int i = 0; i < Ab.rows(); ++i)
        if (D(k, i) != 0.0) want.emplace_back(i, D(k, i));
      nonzero += static_cast<long>(want.size());
      ASSERT_EQ(S.start[k + 1] - S.start[k], static_cast<int>(want.size())) << what << " objective " << k;
      for (std::size_t q = 0; q < want.size(); ++q) {
        EXPECT_EQ(S.index[static_cast<std::size_t>(S.start[k]) + q], want[q].first) << what << " objective " << k;
        EXPECT_EQ(S.values[static_cast<std::size_t>(S.start[k]) + q], want[q].second) << what << " objective " << k;
      }
    }
  };
  long nonzero = 0;
  same(A, Eigen::VectorXd::Ones(r), "cold", nonzero);
  EXPECT_GT(nonzero, 0);
  for (int t = 0; t < 4; ++t) {
    Eigen::VectorXd b(r);
    for (int i = 0; i < r; ++i) b[i] = (t < 2 ? 1.0 : 2.0 * t) * u(rng);
    same(A, b, "warm", nonzero);
    EXPECT_GT(nonzero, 0);
  }
  EXPECT_GT(sparse_lp.cachedSolves(), 2 * K);  // the warm path answered most of them
  // An empty polytope: no objective optimal, every row empty.
  Eigen::MatrixXd A2(r + 2, n);
  A2.topRows(r) = A;
  A2.row(r) = Eigen::VectorXd::Unit(n, 0).transpose();
  A2.row(r + 1) = -Eigen::VectorXd::Unit(n, 0).transpose();
  Eigen::VectorXd b2 = Eigen::VectorXd::Constant(r + 2, -1.0);
  same(A2, b2, "infeasible", nonzero);
  EXPECT_EQ(nonzero, 0);
}

TEST(SetsLp, RedundancyRemovalKeepsTheSet) {
  design::GlpkLpSolver lp;
  // Unit box plus redundant rows x + y ≤ 3 and a duplicate of x ≤ 1 scaled by 2.
  Eigen::MatrixXd H(6, 2);
  H << 1, 0, -1, 0, 0, 1, 0, -1, 1, 1, 2, 0;
  Eigen::VectorXd h(6);
  h << 1, 1, 1, 1, 3, 2;
  const core::HPolytope S(H, h);
  const core::HPolytope R = design::removeRedundantRows(S, lp);
  EXPECT_EQ(R.rows(), 4);
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int k = 0; k < 20; ++k) {
    const Eigen::Vector2d d(g(rng), g(rng));
    EXPECT_NEAR(S.support(d, lp).value, R.support(d, lp).value, 1e-12);
  }
}
