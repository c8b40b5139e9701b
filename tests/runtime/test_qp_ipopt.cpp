// QP solver against an independent solver: the 1000 seeded random stage QPs of test_qp.cpp (500
// drone-sized on the fixed-size path, 500 random sizes on the dynamic path), written in the sparse
// form of docs/qp-format.md and solved by Ipopt. Agreement norm: max over every entry of x and u of
// |ours − Ipopt| ≤ 1e-6 · (1 + max |Ipopt's x, u|). Also: the sparse form of our solution meets
// the KKT conditions of the sparse QP (checks toSparse / toSparsePoint against the stage form).
#include "qp_ipopt_reference.hpp"
#include "test_qp_support.hpp"
#include "qp_family_solvers.hpp"

#include <sanitizer.hpp>

#include <gtest/gtest.h>

namespace tubewalk::test {
namespace {

using runtime::QpSettings;
using runtime::QpSolver;
using runtime::SolveStatus;

constexpr double kIpoptAgreement = 1e-6;  // acceptance: agreement with Ipopt (relative to 1 + |z|)
constexpr double kSparseKktTol = 1e-8;    // our solution in the sparse form (double)

using DroneQp = runtime::StageQp<double, 6, 2, 6, 20, 8>;
using DroneSolver = QpSolver<double, 6, 2, 6, 20, 8>;
using DynSolver = QpSolver<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic>;

/// max |ours − Ipopt| over x and u, divided by 1 + max |Ipopt's x, u|.
double primalDistance(const runtime::SparseQp& s, const std::vector<double>& ours, const std::vector<double>& ref) {
  const auto nxu = static_cast<std::size_t>(s.tOffset());
  double diff = 0, scale = 0;
  for (std::size_t j = 0; j < nxu; ++j) {
    diff = std::max(diff, std::abs(ours[j] - ref[j]));
    scale = std::max(scale, std::abs(ref[j]));
  }
  return diff / (1.0 + scale);
}

struct Tally {
  double worst_distance = 0, worst_kkt = 0;
  int compared = 0;
};

template <class Qp, class Sol>
void compareWithIpopt(const Qp& qp, const Sol& sol, const std::string& what, Tally& tally) {
  const runtime::SparseQp s = runtime::toSparse(qp);
  const runtime::SparsePoint p = runtime::toSparsePoint(qp, sol);
  const runtime::SparseKkt k = runtime::checkSparseKkt(s, p);
  EXPECT_LE(k.worst(), kSparseKktTol) << what << ": stat " << k.stationarity << " primal " << k.primal << " sign "
                                      << k.dual_sign << " comp " << k.complementarity;
  const IpoptQpResult ref = solveWithIpopt(s);
  ASSERT_TRUE(ref.solved) << what << ": Ipopt status " << ref.status;
  const double dist = primalDistance(s, p.z, ref.z);
  EXPECT_LE(dist, kIpoptAgreement) << what;
  tally.worst_distance = std::max(tally.worst_distance, dist);
  tally.worst_kkt = std::max(tally.worst_kkt, k.worst());
  ++tally.compared;
}

// The agreement over 500 seeds per family is the Release run's proof. Under ASan+UBSan
// (TUBEWALK_TEST_ASAN, tests/support/sanitizer.hpp) these loops check memory and undefined behaviour on the same
// code paths, where Ipopt's allocations through ASan's malloc make each QP ~15x slower; the first
// 100 seeds of the dynamic family draw every n, m, N and row count (decision 136).
#if TUBEWALK_TEST_ASAN
constexpr unsigned kRandomQps = 100;
#else
constexpr unsigned kRandomQps = 500;
#endif

TEST(QpSolverIpopt, RandomDroneSizedQpsAgreeWithIpopt) {
  DroneSolver solver({6, 2, 6, 20, 8}, tightQpSettings());
  Tally tally;
  for (unsigned seed = 0; seed < kRandomQps; ++seed) {
    const DroneQp qp = convertQp<DroneQp>(randomQp(seededQpOptions(seed, 6, 2, 6, 20), seed));
    ASSERT_EQ(solver.solve(qp), SolveStatus::kSolved) << "seed " << seed;
    compareWithIpopt(qp, solver.solution(), "seed " + std::to_string(seed), tally);
  }
  EXPECT_EQ(tally.compared, static_cast<int>(kRandomQps));
  RecordProperty("worst_distance", std::to_string(tally.worst_distance));
  std::printf("drone-sized: %d QPs, worst distance to Ipopt %.3g, worst sparse KKT %.3g\n", tally.compared,
              tally.worst_distance, tally.worst_kkt);
}

TEST(QpSolverIpopt, RandomDynamicSizedQpsAgreeWithIpopt) {
  std::mt19937 rng(7);  // the size sequence of test_qp.cpp
  Tally tally;
  for (unsigned seed = 1000; seed < 1000 + kRandomQps; ++seed) {
    const int nx = 1 + static_cast<int>(rng() % 8), nu = 1 + static_cast<int>(rng() % 4);
    const int N = 1 + static_cast<int>(rng() % 15), rows = static_cast<int>(rng() % 13);
    const DynQp qp = randomQp(seededQpOptions(seed, nx, nu, N, rows), seed);
    DynSolver solver(qp.dims, tightQpSettings());
    ASSERT_EQ(solver.solve(qp), SolveStatus::kSolved) << "seed " << seed;
    compareWithIpopt(qp, solver.solution(),
                     "seed " + std::to_string(seed) + " n " + std::to_string(nx) + " m " + std::to_string(nu) + " N " +
                         std::to_string(N),
                     tally);
  }
  EXPECT_EQ(tally.compared, static_cast<int>(kRandomQps));
  std::printf("random sizes: %d QPs, worst distance to Ipopt %.3g, worst sparse KKT %.3g\n", tally.compared,
              tally.worst_distance, tally.worst_kkt);
}

TEST(QpSolverIpopt, SparseFormOfAFixedStartQp) {
  // x_0 = x0_fixed is an equality row and the x_0 bounds are dropped, as in the solver.
  RandomQpOptions o;
  o.nx = 3;
  o.nu = 1;
  o.horizon = 4;
  o.fixed_start = true;
  o.terminal = TerminalKind::kSoftEquality;
  const DynQp qp = randomQp(o, 5);
  const runtime::SparseQp s = runtime::toSparse(qp);
  EXPECT_EQ(s.n_vars, 3 * 5 + 4 + 3);
  EXPECT_EQ(s.n_eq, 3 + 3 * 4);
  EXPECT_EQ(s.n_ineq, 2 * 3);
  for (int k = 0; k < 3; ++k) {
    EXPECT_FALSE(std::isfinite(s.lb[static_cast<std::size_t>(k)]));
    EXPECT_FALSE(std::isfinite(s.ub[static_cast<std::size_t>(k)]));
  }
  for (const auto& t : s.H) EXPECT_GE(t.row, t.col) << "H must hold its lower triangle only";
}

}  // namespace
}  // namespace tubewalk::test
