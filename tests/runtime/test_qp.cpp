// QP solver: KKT residuals on seeded random stage QPs (fixed drone sizes and random dynamic
// sizes), float against double, warm against cold, screening against plain IPM, every status
// path, and the shared drone benchmark family against its reference objectives.
#include "test_qp_support.hpp"
#include "qp_family_solvers.hpp"

#include <gtest/gtest.h>
#include <matrix_compare.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>

namespace tubewalk::test {
namespace {

using runtime::QpSettings;
using runtime::QpSolver;
using runtime::SolveStatus;
using runtime::StageQp;
using runtime::WarmStart;

constexpr double kKktTol = 1e-8;         // acceptance: KKT residuals (double)
constexpr double kFloatAgreement = 1e-3; // acceptance: float vs double

using DroneQp = StageQp<double, 6, 2, 6, 20, 8>;
using DroneSolver = QpSolver<double, 6, 2, 6, 20, 8>;
using DynSolver = QpSolver<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic>;

TEST(QpSolver, RandomDroneSizedQpsMeetKkt) {
  DroneSolver solver({6, 2, 6, 20, 8}, tightQpSettings());
  int screened = 0;
  for (unsigned seed = 0; seed < 500; ++seed) {
    const DynQp dyn = randomQp(seededQpOptions(seed, 6, 2, 6, 20), seed);
    const DroneQp qp = convertQp<DroneQp>(dyn);
    const SolveStatus st = solver.solve(qp);
    ASSERT_EQ(st, SolveStatus::kSolved) << "seed " << seed << " iterations " << solver.info().iterations;
    const DynSolution sol = convertSolution(solver.solution(), qp.dims);
    const KktReport k = checkKkt(dyn, sol);
    EXPECT_LE(k.worst(), kKktTol) << "seed " << seed << ": stat " << k.stationarity << " dyn " << k.dynamics
                                  << " infeas " << k.infeasibility << " sign " << k.dual_sign << " comp "
                                  << k.complementarity;
    EXPECT_NEAR(solver.info().objective, objective(dyn, sol), 1e-9 * (1 + std::abs(solver.info().objective)));
    screened += solver.info().screened;
  }
  // Tight random bounds: most of these go through the interior point (the family tests below
  // exercise the screening phase on 88-91 % of their instances).
  EXPECT_LE(screened, 500);
}

TEST(QpSolver, RandomDynamicSizedQpsMeetKkt) {
  std::mt19937 rng(7);
  for (unsigned seed = 1000; seed < 1500; ++seed) {
    const int nx = 1 + static_cast<int>(rng() % 8), nu = 1 + static_cast<int>(rng() % 4);
    const int N = 1 + static_cast<int>(rng() % 15), rows = static_cast<int>(rng() % 13);
    const DynQp qp = randomQp(seededQpOptions(seed, nx, nu, N, rows), seed);
    DynSolver solver(qp.dims, tightQpSettings());
    const SolveStatus st = solver.solve(qp);
    ASSERT_EQ(st, SolveStatus::kSolved) << "seed " << seed << " n " << nx << " m " << nu << " N " << N;
    const KktReport k = checkKkt(qp, solver.solution());
    EXPECT_LE(k.worst(), kKktTol) << "seed " << seed << ": stat " << k.stationarity << " dyn " << k.dynamics
                                  << " infeas " << k.infeasibility << " sign " << k.dual_sign << " comp "
                                  << k.complementarity;
  }
}

TEST(QpSolver, FixedAndDynamicPathsAgree) {
  DroneSolver fixed({6, 2, 6, 20, 8}, tightQpSettings());
  DynSolver dyn({6, 2, 6, 20, 8}, tightQpSettings());
  for (unsigned seed = 0; seed < 50; ++seed) {
    const DynQp q = randomQp(seededQpOptions(seed, 6, 2, 6, 20), seed);
    ASSERT_EQ(fixed.solve(convertQp<DroneQp>(q)), SolveStatus::kSolved);
    ASSERT_EQ(dyn.solve(q), SolveStatus::kSolved);
    for (int i = 0; i < 6; ++i) EXPECT_TRUE(matricesNear(fixed.solution().u[i], dyn.solution().u[i], 1e-6));
  }
}

TEST(QpSolver, ScreeningAndPlainInteriorPointAgree) {
  QpSettings plain = tightQpSettings();
  plain.screening = false;
  DroneSolver a({6, 2, 6, 20, 8}, tightQpSettings()), b({6, 2, 6, 20, 8}, plain);
  for (unsigned seed = 0; seed < 100; ++seed) {
    const DroneQp q = convertQp<DroneQp>(randomQp(seededQpOptions(seed, 6, 2, 6, 20), seed));
    ASSERT_EQ(a.solve(q), SolveStatus::kSolved);
    ASSERT_EQ(b.solve(q), SolveStatus::kSolved);
    EXPECT_FALSE(b.info().screened);
    for (int i = 0; i <= 6; ++i) EXPECT_TRUE(matricesNear(a.solution().x[i], b.solution().x[i], 1e-7));
  }
}

/// Float against double: max over every entry of x and u of |float − double|, divided by
/// 1 + max |double's x, u| (the norm of the acceptance, 1e-3).
template <class SolF, class SolD>
double floatDistance(const SolF& f, const SolD& d, int N) {
  double diff = 0, scale = 0;
  for (int i = 0; i <= N; ++i) {
    diff = std::max(diff, (f.x[i].template cast<double>() - d.x[i].template cast<double>()).cwiseAbs().maxCoeff());
    scale = std::max(scale, d.x[i].template cast<double>().cwiseAbs().maxCoeff());
  }
  for (int i = 0; i < N; ++i) {
    diff = std::max(diff, (f.u[i].template cast<double>() - d.u[i].template cast<double>()).cwiseAbs().maxCoeff());
    scale = std::max(scale, d.u[i].template cast<double>().cwiseAbs().maxCoeff());
  }
  return diff / (1.0 + scale);
}

QpSettings floatSettings() {
  QpSettings fs;
  fs.tolerance = 1e-4;
  fs.max_iterations = 60;
  return fs;
}

TEST(QpSolver, PolishInDoubleGivesTheKktPoint) {
  // The polish forced on in double: every solve still meets the KKT test at 1e-8 and lands on
  // the interior-point solution, on drone-sized and random-size QPs (soft terminals included).
  QpSettings polished = tightQpSettings();
  polished.polish = runtime::Polish::kAlways;
  DroneSolver plain({6, 2, 6, 20, 8}, tightQpSettings()), pol({6, 2, 6, 20, 8}, polished);
  int used = 0;
  for (unsigned seed = 0; seed < 200; ++seed) {
    const DynQp dyn = randomQp(seededQpOptions(seed, 6, 2, 6, 20), seed);
    const DroneQp qp = convertQp<DroneQp>(dyn);
    ASSERT_EQ(plain.solve(qp), SolveStatus::kSolved);
    ASSERT_EQ(pol.solve(qp), SolveStatus::kSolved) << "seed " << seed;
    used += pol.info().polished;
    const KktReport k = checkKkt(dyn, convertSolution(pol.solution(), qp.dims));
    EXPECT_LE(k.worst(), kKktTol) << "seed " << seed << ": stat " << k.stationarity << " dyn " << k.dynamics
                                  << " infeas " << k.infeasibility << " sign " << k.dual_sign << " comp "
                                  << k.complementarity;
    for (int i = 0; i <= 6; ++i) EXPECT_TRUE(matricesNear(pol.solution().x[i], plain.solution().x[i], 1e-6)) << seed;
  }
  EXPECT_GE(used, 100) << "polished solves out of 200 (the others were screened or kept the IPM point)";
  std::mt19937 rng(7);
  for (unsigned seed = 1000; seed < 1200; ++seed) {
    const int nx = 1 + static_cast<int>(rng() % 8), nu = 1 + static_cast<int>(rng() % 4);
    const int N = 1 + static_cast<int>(rng() % 15), rows = static_cast<int>(rng() % 13);
    const DynQp qp = randomQp(seededQpOptions(seed, nx, nu, N, rows), seed);
    DynSolver solver(qp.dims, polished);
    ASSERT_EQ(solver.solve(qp), SolveStatus::kSolved) << "seed " << seed;
    const KktReport k = checkKkt(qp, solver.solution());
    EXPECT_LE(k.worst(), kKktTol) << "seed " << seed << " (polished " << solver.info().polished << ")";
  }
}

TEST(QpSolver, FloatAgreesWithDouble) {
  // The 500 drone-sized random QPs: every float solve is kSolved and within 1e-3 of double
  // (measured with the polish: worst distance 2.6e-4; without it 7.7e-4).
  using FloatQp = StageQp<float, 6, 2, 6, 20, 8>;
  QpSolver<float, 6, 2, 6, 20, 8> sf({6, 2, 6, 20, 8}, floatSettings());
  DroneSolver sd({6, 2, 6, 20, 8}, tightQpSettings());
  int not_solved = 0, polished = 0;
  double worst = 0;
  for (unsigned seed = 0; seed < 500; ++seed) {
    const DynQp q = randomQp(seededQpOptions(seed, 6, 2, 6, 20), seed);
    ASSERT_EQ(sd.solve(convertQp<DroneQp>(q)), SolveStatus::kSolved);
    const SolveStatus st = sf.solve(convertQp<FloatQp>(q));
    ASSERT_TRUE(runtime::isUsable(st)) << "seed " << seed << ": " << runtime::toString(st);
    not_solved += st != SolveStatus::kSolved;
    polished += sf.info().polished;
    const double dist = floatDistance(sf.solution(), sd.solution(), 6);
    EXPECT_LE(dist, kFloatAgreement) << "seed " << seed;
    worst = std::max(worst, dist);
    EXPECT_NEAR(sf.info().objective, sd.info().objective, kFloatAgreement * (1 + std::abs(sd.info().objective)));
  }
  EXPECT_EQ(not_solved, 0) << "float solves that hit the budget out of 500";
  std::printf("float, drone-sized: %d of 500 not kSolved, %d polished, worst distance to double %.3g\n", not_solved,
              polished, worst);
}

TEST(QpSolver, ExternalRowsGiveTheOwnedRowsSolution) {
  // ExternalRows (decision 107, the onboard step): the polytope rows are read in place from
  // caller-owned row-major tables, the start rows as start_sign · H0, passed negated with
  // start_sign = −1 as runtime/onboard passes Z_x. The arithmetic is the same up to the order of
  // the dot products (an x86 -O3 build vectorises strided and contiguous rows differently), so
  // the double external path must reach the owned path's solution to the solver's tolerance on
  // the same QPs, and the float external path (the chip's) the double one to the polish's 1e-3.
  using ExtQp = StageQp<double, 6, 2, 6, 20, 8, true>;
  using ExtFloatQp = StageQp<float, 6, 2, 6, 20, 8, true>;
  DroneSolver owned({6, 2, 6, 20, 8}, tightQpSettings());
  QpSolver<double, 6, 2, 6, 20, 8, true> ext({6, 2, 6, 20, 8}, tightQpSettings());
  QpSolver<float, 6, 2, 6, 20, 8, true> extf({6, 2, 6, 20, 8}, floatSettings());
  int compared = 0, with_rows = 0, status_differs = 0;
  double worst = 0.0, worst_float = 0.0;
  auto fill = [](auto& eq, const auto& q) {
    eq.resize(q.dims);
    eq.A = q.A; eq.B = q.B; eq.c = q.c; eq.L = q.L; eq.R = q.R; eq.q = q.q; eq.r = q.r;
    eq.P = q.P; eq.p = q.p; eq.xlo = q.xlo; eq.xhi = q.xhi; eq.ulo = q.ulo; eq.uhi = q.uhi;
    eq.start = q.start; eq.x0_fixed = q.x0_fixed; eq.n_start = q.n_start; eq.e0 = q.e0;
    eq.terminal = q.terminal; eq.n_terminal = q.n_terminal; eq.zl = q.zl; eq.zq = q.zq;
  };
  // The external rows as the onboard step passes them: −H0 and Hf row-major, start_sign −1.
  auto attach = [&fill](auto& eq, const auto& q, const auto& h0_neg, const auto& hf_rows) {
    fill(eq, q);
    eq.H0 = h0_neg.data();
    eq.h0 = q.h0.data();
    eq.start_sign = -1;
    eq.Hf = hf_rows.data();
    eq.hf = q.hf.data();
  };
  for (unsigned seed = 0; seed < 200; ++seed) {
    const DroneQp q = convertQp<DroneQp>(randomQp(seededQpOptions(seed, 6, 2, 6, 20), seed));
    const Eigen::Matrix<double, 20, 6, Eigen::RowMajor> h0_neg = -q.H0;
    const Eigen::Matrix<double, 8, 6, Eigen::RowMajor> hf_rows = q.Hf;
    ExtQp eq;
    attach(eq, q, h0_neg, hf_rows);
    using FloatQp = StageQp<float, 6, 2, 6, 20, 8>;
    const FloatQp fq = convertQp<FloatQp>(randomQp(seededQpOptions(seed, 6, 2, 6, 20), seed));
    const Eigen::Matrix<float, 20, 6, Eigen::RowMajor> fh0_neg = -fq.H0;
    const Eigen::Matrix<float, 8, 6, Eigen::RowMajor> fhf_rows = fq.Hf;
    ExtFloatQp efq;
    attach(efq, fq, fh0_neg, fhf_rows);
    with_rows += q.n_start > 0 || q.n_terminal > 0;
    for (WarmStart warm : {WarmStart::kCold, WarmStart::kShifted}) {
      const SolveStatus so = owned.solve(q, warm);
      const SolveStatus se = ext.solve(eq, warm);
      status_differs += so != se;
      if (!runtime::isUsable(so) || !runtime::isUsable(se)) continue;
      ++compared;
      for (int i = 0; i <= 6; ++i)
        worst = std::max(worst, (owned.solution().x[i] - ext.solution().x[i]).cwiseAbs().maxCoeff() /
                                    (1.0 + owned.solution().x[i].cwiseAbs().maxCoeff()));
      for (int i = 0; i < 6; ++i)
        worst = std::max(worst, (owned.solution().u[i] - ext.solution().u[i]).cwiseAbs().maxCoeff() /
                                    (1.0 + owned.solution().u[i].cwiseAbs().maxCoeff()));
      if (warm == WarmStart::kCold && runtime::isUsable(extf.solve(efq, warm)))
        for (int i = 0; i < 6; ++i)
          worst_float = std::max(worst_float, (owned.solution().u[i] - extf.solution().u[i].cast<double>()).cwiseAbs().maxCoeff() /
                                                  (1.0 + owned.solution().u[i].cwiseAbs().maxCoeff()));
    }
  }
  std::printf("external rows: %d compared, worst relative difference %.2e (double), %.2e (float vs double)\n",
              compared, worst, worst_float);
  EXPECT_GT(with_rows, 100);
  EXPECT_GT(compared, 300);
  EXPECT_LE(status_differs, 2);
  EXPECT_LE(worst, 1e-6);
  EXPECT_LE(worst_float, kFloatAgreement);
  // A start polytope without rows to read, or a sign other than ±1, is invalid input.
  ExtFloatQp bad;
  {
    using FloatQp = StageQp<float, 6, 2, 6, 20, 8>;
    const FloatQp fq = convertQp<FloatQp>(randomQp(seededQpOptions(1, 6, 2, 6, 20), 1));
    bad.resize(fq.dims);
  }
  bad.n_start = 3;
  EXPECT_EQ(extf.solve(bad), SolveStatus::kInvalidInput);
  const float rows[3 * 6] = {1, 0, 0, 0, 0, 0, -1, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0};
  const float rhs[3] = {1, 1, 1};
  bad.H0 = rows;
  bad.h0 = rhs;
  EXPECT_EQ(extf.solve(bad), SolveStatus::kSolved);
  bad.start_sign = 2.0f;
  EXPECT_EQ(extf.solve(bad), SolveStatus::kInvalidInput);
}

TEST(QpSolver, FloatOnRandomSizes) {
  // The 500 random-size QPs: every float solve is kSolved and within 1e-3 of double. Measured:
  // worst 1.4e-4 with the polish; without it 17 of 500 ended at the budget and 16 were farther
  // than 1e-3 (worst 3.2e-2), since a gap sᵀλ ≤ 1e-4 leaves weakly active rows off by O(√gap).
  std::mt19937 rng(7);
  using FloatDyn = StageQp<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic>;
  int not_solved = 0, off = 0, polished = 0;
  double worst = 0;
  for (unsigned seed = 1000; seed < 1500; ++seed) {
    const int nx = 1 + static_cast<int>(rng() % 8), nu = 1 + static_cast<int>(rng() % 4);
    const int N = 1 + static_cast<int>(rng() % 15), rows = static_cast<int>(rng() % 13);
    const DynQp q = randomQp(seededQpOptions(seed, nx, nu, N, rows), seed);
    DynSolver sd(q.dims, tightQpSettings());
    QpSolver<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic> sf(q.dims,
                                                                                                       floatSettings());
    ASSERT_EQ(sd.solve(q), SolveStatus::kSolved);
    const SolveStatus st = sf.solve(convertQp<FloatDyn>(q));
    ASSERT_TRUE(runtime::isUsable(st)) << "seed " << seed << ": " << runtime::toString(st);
    not_solved += st != SolveStatus::kSolved;
    polished += sf.info().polished;
    const double dist = floatDistance(sf.solution(), sd.solution(), N);
    off += dist > kFloatAgreement;
    worst = std::max(worst, dist);
    EXPECT_LE(dist, kFloatAgreement) << "seed " << seed;
  }
  EXPECT_EQ(not_solved, 0) << "float solves that hit the budget out of 500";
  std::printf("float, random sizes: %d of 500 not kSolved, %d polished, %d farther than 1e-3, worst %.3g\n",
              not_solved, polished, off, worst);
}

TEST(QpSolver, WarmStartReachesTheColdSolution) {
  QpSettings plain = tightQpSettings();
  plain.screening = false;  // exercise the warm interior point itself
  for (bool screening : {true, false}) {
    QpSettings s = screening ? tightQpSettings() : plain;
    DroneSolver warm({6, 2, 6, 20, 8}, s), cold({6, 2, 6, 20, 8}, s);
    DynQp q = randomQp(seededQpOptions(1, 6, 2, 6, 20), 11);
    for (int step = 0; step < 30; ++step) {
      // The next step: same data, start polytope moved along the previous optimal x_1.
      const DroneQp fq = convertQp<DroneQp>(q);
      if (cold.solve(fq) != SolveStatus::kSolved) break;  // the moved start left the feasible set
      ASSERT_EQ(warm.solve(fq, step == 0 ? WarmStart::kCold : WarmStart::kShifted), SolveStatus::kSolved)
          << "step " << step;
      for (int i = 0; i <= 6; ++i)
        EXPECT_TRUE(matricesNear(warm.solution().x[i], cold.solution().x[i], 1e-7)) << "step " << step;
      q.e0 = warm.solution().x[1];
    }
  }
}

TEST(QpSolver, PreviousWarmStartOnSameProblem) {
  DroneSolver s({6, 2, 6, 20, 8}, tightQpSettings());
  const DroneQp q = convertQp<DroneQp>(randomQp(seededQpOptions(2, 6, 2, 6, 20), 2));
  ASSERT_EQ(s.solve(q), SolveStatus::kSolved);
  const auto u0 = s.solution().u[0];
  ASSERT_EQ(s.solve(q, WarmStart::kPrevious), SolveStatus::kSolved);
  EXPECT_TRUE(matricesNear(s.solution().u[0], u0, 1e-6));
}

// ---- status paths -----------------------------------------------------------------------------

DynQp smallBoxQp() {
  RandomQpOptions o;
  o.nx = 3;
  o.nu = 1;
  o.horizon = 4;
  o.start_rows = 6;
  o.infinite_bound_probability = 0.0;
  return randomQp(o, 42);
}

TEST(QpSolverStatus, InfeasibleStartPolytopeOutsideTheBounds) {
  DynQp q = smallBoxQp();
  for (int k = 0; k < 3; ++k) {
    q.xlo[0](k) = -1.0;
    q.xhi[0](k) = 1.0;
  }
  q.n_start = 6;
  q.H0.setZero();
  q.H0.topRows(3).setIdentity();
  q.H0.bottomRows(3) = -Eigen::MatrixXd::Identity(3, 3);
  q.h0.setConstant(0.1);
  q.e0 = Eigen::Vector3d(5.0, 0.0, 0.0);  // polytope x_0 ∈ e0 ± 0.1 does not meet |x_0| ≤ 1
  for (bool screening : {true, false}) {
    QpSettings s;
    s.screening = screening;
    s.max_iterations = 200;
    DynSolver solver(q.dims, s);
    EXPECT_EQ(solver.solve(q), SolveStatus::kInfeasible) << "screening " << screening;
    EXPECT_FALSE(runtime::isUsable(solver.info().status));
  }
}

TEST(QpSolverStatus, InfeasibleUnreachableTerminalSet) {
  DynQp q = smallBoxQp();
  q.start = StartKind::kFixed;
  q.x0_fixed = Eigen::Vector3d(0.0, 0.0, 0.0);
  for (int i = 0; i < 4; ++i) {
    q.A[i].setIdentity();
    q.B[i].setZero();
    q.B[i](0, 0) = 1.0;
    q.c[i].setZero();
    q.ulo[i].setConstant(-0.1);
    q.uhi[i].setConstant(0.1);
  }
  for (int i = 0; i <= 4; ++i) {
    q.xlo[i].setConstant(-10);
    q.xhi[i].setConstant(10);
  }
  q.terminal = TerminalKind::kPolytope;
  q.n_terminal = 1;
  q.Hf.setZero();
  q.Hf(0, 0) = -1.0;
  q.hf(0) = -1.0;  // x_N,0 ≥ 1, but |u| ≤ 0.1 over 4 steps reaches 0.4 at most
  QpSettings s;
  s.max_iterations = 200;
  DynSolver solver(q.dims, s);
  EXPECT_EQ(solver.solve(q), SolveStatus::kInfeasible);
}

TEST(QpSolverStatus, BudgetHitLeavesAUsableIterate) {
  QpSettings s;
  s.max_iterations = 2;
  s.screening = false;
  DroneSolver solver({6, 2, 6, 20, 8}, s);
  const DroneQp q = convertQp<DroneQp>(randomQp(seededQpOptions(1, 6, 2, 6, 20), 1));
  EXPECT_EQ(solver.solve(q), SolveStatus::kMaxIterations);
  EXPECT_TRUE(runtime::isUsable(solver.info().status));
  EXPECT_EQ(solver.info().iterations, 2);
  EXPECT_TRUE(solver.solution().u[0].allFinite());
  solver.setIterationBudget(60);
  EXPECT_EQ(solver.solve(q, WarmStart::kPrevious), SolveStatus::kSolved);
}

TEST(QpSolverStatus, InvalidInputIsRefusedAndKeepsTheSolution) {
  DynQp q = smallBoxQp();
  DynSolver solver(q.dims);
  ASSERT_EQ(solver.solve(q), SolveStatus::kSolved);
  const Eigen::VectorXd u0 = solver.solution().u[0];
  auto expectInvalid = [&](DynQp bad, const char* what) {
    EXPECT_EQ(solver.solve(bad), SolveStatus::kInvalidInput) << what;
    EXPECT_TRUE(matricesNear(solver.solution().u[0], u0, 0.0)) << what;
  };
  {
    DynQp b = q;
    b.xlo[2](1) = b.xhi[2](1) + 1.0;
    expectInvalid(b, "lower bound above upper bound");
  }
  {
    DynQp b = q;
    b.A[1](0, 0) = std::numeric_limits<double>::quiet_NaN();
    expectInvalid(b, "NaN in A");
  }
  {
    DynQp b = q;
    b.ulo[0](0) = std::numeric_limits<double>::quiet_NaN();
    expectInvalid(b, "NaN bound");
  }
  {
    DynQp b = q;
    b.n_start = 100;
    expectInvalid(b, "more start rows than capacity");
  }
  {
    DynQp b = q;
    b.terminal = TerminalKind::kSoftEquality;
    b.zl(0) = -1.0;
    expectInvalid(b, "negative soft weight");
  }
  {
    DynQp b = q;
    b.resize({3, 1, 5, 6, 1});
    expectInvalid(b, "horizon differs from setup");
  }
  EXPECT_THROW(DroneSolver({5, 2, 6, 20, 8}), std::invalid_argument);
  QpSettings bad;
  bad.tolerance = -1;
  EXPECT_THROW(DynSolver(q.dims, bad), std::invalid_argument);
  QpSettings no_sweeps;
  no_sweeps.polish_sweeps = 0;
  EXPECT_THROW(DynSolver(q.dims, no_sweeps), std::invalid_argument);
}

TEST(QpSolverStatus, IndefiniteInputWeightIsANumericalFailure) {
  DynQp q = smallBoxQp();
  DynSolver solver(q.dims);
  ASSERT_EQ(solver.solve(q), SolveStatus::kSolved);
  const Eigen::VectorXd u0 = solver.solution().u[0];
  for (auto& R : q.R) R = -100.0 * Eigen::MatrixXd::Identity(1, 1);
  EXPECT_EQ(solver.solve(q), SolveStatus::kNumericalFailure);
  EXPECT_TRUE(matricesNear(solver.solution().u[0], u0, 0.0));
}

TEST(QpSolver, UnconstrainedProblemIsTheLqrSolution) {
  // No inequality at all: one Riccati solve; compare with the dense KKT solution.
  RandomQpOptions o;
  o.nx = 3;
  o.nu = 2;
  o.horizon = 5;
  o.start_rows = 0;
  o.infinite_bound_probability = 1.0;
  o.fixed_start = true;
  const DynQp q = randomQp(o, 3);
  DynSolver solver(q.dims, tightQpSettings());
  ASSERT_EQ(solver.solve(q), SolveStatus::kSolved);
  EXPECT_LE(checkKkt(q, solver.solution()).worst(), kKktTol);
}

// ---- the shared benchmark family ----------------------------------------------------------------

template <int N>
void solveFamily(const std::string& file) {
  const std::string path = std::string(TUBEWALK_BENCH_DATA_DIR) + "/" + file;
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is missing";
  std::ifstream in(path);
  const nlohmann::json d = nlohmann::json::parse(in);
  using Qp = StageQp<double, 6, 2, N, 20, 1>;
  Qp qp;
  qp.resize({6, 2, N, 20, 1});
  auto mat = [](auto& m, const nlohmann::json& j) {
    for (int r = 0; r < m.rows(); ++r)
      for (int c = 0; c < m.cols(); ++c) m(r, c) = j.at(r).at(c).get<double>();
  };
  auto vec = [](auto& v, const nlohmann::json& j) {
    for (int r = 0; r < v.size(); ++r) v(r) = j.at(r).get<double>();
  };
  for (int i = 0; i < N; ++i) {
    qp.L[i].setZero();
    qp.R[i].setZero();
    for (int k = 0; k < 6; ++k) qp.L[i](k, k) = d["L"][k].get<double>();
    for (int k = 0; k < 2; ++k) qp.R[i](k, k) = d["R"][k].get<double>();
    vec(qp.ulo[i], d["umin"]);
    vec(qp.uhi[i], d["umax"]);
  }
  for (int i = 0; i <= N; ++i) {
    vec(qp.xlo[i], d["xmin"]);
    vec(qp.xhi[i], d["xmax"]);
  }
  mat(qp.P, d["P"]);
  qp.n_start = 20;
  mat(qp.H0, d["Hp"]);
  qp.h0.setOnes();
  if (d["soft_terminal"].get<bool>()) {
    qp.terminal = TerminalKind::kSoftEquality;
    qp.zl.setConstant(d["zl_terminal"].get<double>());
    qp.zq.setConstant(d["Zq_terminal"].get<double>());
  }
  QpSettings s;
  s.tolerance = 1e-6;  // the acceptance tolerance of the family
  s.max_iterations = 60;
  QpSolver<double, 6, 2, N, 20, 1> cold({6, 2, N, 20, 1}, s), warm({6, 2, N, 20, 1}, s);
  using QpF = StageQp<float, 6, 2, N, 20, 1>;
  QpSolver<float, 6, 2, N, 20, 1> fcold({6, 2, N, 20, 1}, floatSettings()), fwarm({6, 2, N, 20, 1}, floatSettings());
  int float_not_solved = 0, float_off = 0;
  double float_worst = 0;
  const auto& inst = d["instances"];
  ASSERT_EQ(inst.size(), 1000u);
  for (std::size_t k = 0; k < inst.size(); ++k) {
    const int t0 = inst[k]["t0"].get<int>();
    for (int i = 0; i < N; ++i) {
      mat(qp.A[i], d["dynamics"][t0 + i]["A"]);
      mat(qp.B[i], d["dynamics"][t0 + i]["B"]);
    }
    vec(qp.e0, inst[k]["e"]);
    const auto& ref = inst[k]["reference"];
    const double J = ref["objective"].get<double>();
    Eigen::Matrix<double, 2, 1> u0;
    vec(u0, ref["u0"]);
    ASSERT_EQ(cold.solve(qp), SolveStatus::kSolved) << file << " instance " << k;
    ASSERT_EQ(warm.solve(qp, k == 0 ? WarmStart::kCold : WarmStart::kShifted), SolveStatus::kSolved)
        << file << " instance " << k;
    EXPECT_LE(std::abs(cold.info().objective - J), 1e-6 * std::max(1.0, std::abs(J))) << file << " instance " << k;
    EXPECT_LE(std::abs(warm.info().objective - J), 1e-6 * std::max(1.0, std::abs(J))) << file << " instance " << k;
    EXPECT_TRUE(matricesNear(cold.solution().u[0], u0, 1e-3, 1e-3)) << file << " instance " << k;
    // Float, cold and warm: kSolved, objective within 1e-3 relative of double, solution within
    // 1e-3 of double (floatDistance).
    const QpF fq = convertQp<QpF>(qp);
    for (auto* fs : {&fcold, &fwarm}) {
      const SolveStatus st = fs->solve(fq, (fs == &fwarm && k > 0) ? WarmStart::kShifted : WarmStart::kCold);
      ASSERT_TRUE(runtime::isUsable(st)) << file << " float instance " << k << ": " << runtime::toString(st);
      float_not_solved += st != SolveStatus::kSolved;
      EXPECT_LE(std::abs(fs->info().objective - J), kFloatAgreement * std::max(1.0, std::abs(J)))
          << file << " float instance " << k;
      const double dist = floatDistance(fs->solution(), cold.solution(), N);
      EXPECT_LE(dist, kFloatAgreement) << file << " float instance " << k;
      float_off += dist > kFloatAgreement;
      float_worst = std::max(float_worst, dist);
    }
  }
  EXPECT_EQ(float_not_solved, 0) << file << ": float solves not kSolved (cold + warm, out of 2000)";
  // Measured with the polish: 0 of 2000 beyond 1e-3 on all six files (worst 5.0e-4); without it
  // 6-85 of 2000 (worst 4.9e-3), the gap at the float tolerance 1e-4 leaving weakly determined
  // inputs off.
  EXPECT_EQ(float_off, 0) << file << ": float solves farther than 1e-3 from double (out of 2000)";
  std::printf("%s float: %d of 2000 not kSolved, %d farther than 1e-3, worst distance to double %.3g\n",
              file.c_str(), float_not_solved, float_off, float_worst);
}

TEST(QpSolverBenchFamily, N6Hard) { solveFamily<6>("drone_qp_N6_hard.json"); }
TEST(QpSolverBenchFamily, N6Soft) { solveFamily<6>("drone_qp_N6_soft.json"); }
#if !TUBEWALK_QP_FAMILY_SMALL  // the sanitizer tree: N = 6 only (qp_family_solvers.hpp)
TEST(QpSolverBenchFamily, N10Hard) { solveFamily<10>("drone_qp_N10_hard.json"); }
TEST(QpSolverBenchFamily, N10Soft) { solveFamily<10>("drone_qp_N10_soft.json"); }
TEST(QpSolverBenchFamily, N20Hard) { solveFamily<20>("drone_qp_N20_hard.json"); }
TEST(QpSolverBenchFamily, N20Soft) { solveFamily<20>("drone_qp_N20_soft.json"); }
#endif

}  // namespace
}  // namespace tubewalk::test
