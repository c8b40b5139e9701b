// Certificates in arithmetic that survives rounding (design/verify.hpp, issue 12): the proved
// bounds are below/above the floating-point values by no more than rounding, and they reject sets
// whose exact slack is 0 or −1e-9 although a floating-point LP check with solver tolerance passes.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include "tubewalk/design/certificate.hpp"
#include "tubewalk/design/lp_glpk.hpp"
#include "tubewalk/design/tube_sets.hpp"
#include "tubewalk/design/verify.hpp"
#include "../../design/src/proof_duals.hpp"

using namespace tubewalk;
using design::verified::IMatrix;

namespace {

MatrixXd randomOrthogonal(int n, std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  MatrixXd M(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) M(i, j) = g(rng);
  return Eigen::HouseholderQR<MatrixXd>(M).householderQ();
}

/// Rows `first`.. of H become random unit directions u of R^3, each with the offset value(u).
template <class Offset>
void randomUnitRows(MatrixXd& H, VectorXd& h, Index first, std::mt19937& rng, Offset value) {
  std::normal_distribution<double> g(0.0, 1.0);
  for (Index k = first; k < H.rows(); ++k) {
    VectorXd u(3);
    for (int j = 0; j < 3; ++j) u[j] = g(rng);
    u.normalize();
    H.row(k) = u.transpose();
    h[k] = value(u);
  }
}

core::HPolytope boxPolytope(const VectorXd& c) {
  const Index n = c.size();
  MatrixXd H(2 * n, n);
  H << MatrixXd::Identity(n, n), -MatrixXd::Identity(n, n);
  VectorXd h(2 * n);
  h << c, c;
  return core::HPolytope(H, h);
}

/// The rotated fixed-point set of the inflated-proof tests: Φ = Tᵀ diag(0.5, −0.25, 0.8) T with a
/// random rotation T (seed 12), W = [−0.1, 0.1]³, Z = {±T e ≤ c} at the fixed point c plus 14
/// implied random unit rows (20 rows: three blocks of the parallel check; the set is the same).
struct RotatedCase {
  MatrixXd Phi;
  core::Box W;
  core::HPolytope Z;
};
RotatedCase rotatedFixedPointCase() {
  std::mt19937 rng(12);
  const MatrixXd T = randomOrthogonal(3, rng);
  const VectorXd d = (VectorXd(3) << 0.5, -0.25, 0.8).finished();
  RotatedCase out;
  out.Phi = T.transpose() * d.asDiagonal() * T;
  out.W = core::Box(VectorXd::Constant(3, -0.1), VectorXd::Constant(3, 0.1));
  VectorXd c(3);
  for (int j = 0; j < 3; ++j) c[j] = 0.1 * T.row(j).cwiseAbs().sum() / (1.0 - std::abs(d[j]));
  MatrixXd Hb(6, 3);
  Hb << T, -T;
  VectorXd hb(6);
  hb << c, c;
  design::GlpkLpSolver lp;
  MatrixXd H(20, 3);
  VectorXd h(20);
  H.topRows(6) = Hb;
  h.head(6) = hb;
  randomUnitRows(H, h, 6, rng, [&](const VectorXd& u) { return 1.5 * lp.maximize(u, Hb, hb).value; });
  out.Z = core::HPolytope(H, h);
  return out;
}

/// Every list y[k] is a dual certificate of its query (row k / |loops|, loop k % |loops|):
/// y ≥ 0 and Hᵀy = Φᵀh_r to 1e-9.
void expectDualCertificates(const design::detail::QueryMultipliers& y, const core::HPolytope& Z,
                            const std::vector<MatrixXd>& loops) {
  for (std::size_t k = 0; k < y.size(); ++k) {
    VectorXd hy = VectorXd::Zero(Z.dim());
    for (const auto& [i, yi] : y[k]) {
      EXPECT_GE(yi, 0.0);
      hy += yi * Z.H.row(i).transpose();
    }
    const VectorXd obj = loops[k % loops.size()].transpose() * Z.H.row(static_cast<Index>(k / loops.size())).transpose();
    EXPECT_LT((hy - obj).lpNorm<Eigen::Infinity>(), 1e-9) << "query " << k;
  }
}

}  // namespace

TEST(VerifyEigen, LowerBoundIsBelowAndCloseToTheSmallestEigenvalue) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 2 + trial % 19;
    const MatrixXd Q = randomOrthogonal(n, rng);
    VectorXd lam(n);
    for (int i = 0; i < n; ++i) lam[i] = u(rng);
    const MatrixXd M = Q * lam.asDiagonal() * Q.transpose();
    const MatrixXd Ms = 0.5 * (M + M.transpose());
    const double exact = Eigen::SelfAdjointEigenSolver<MatrixXd>(Ms).eigenvalues().minCoeff();
    const double lb = design::verified::minEigenvalueLowerBound(design::verified::toInterval(Ms));
    ASSERT_TRUE(std::isfinite(lb));
    EXPECT_LE(lb, exact);
    EXPECT_GE(lb, exact - 1e-10 * (1.0 + lam.cwiseAbs().maxCoeff())) << "n = " << n;
  }
}

TEST(VerifyEigen, IntervalRadiusLowersTheBound) {
  // A matrix known only to ±r per entry: the bound drops by at least... and never exceeds λ_min − 0.
  const MatrixXd M = MatrixXd::Identity(4, 4);
  IMatrix I = design::verified::toInterval(M);
  for (Index i = 0; i < 4; ++i)
    for (Index j = 0; j < 4; ++j) I(i, j) = core::Interval(M(i, j) - 0.01, M(i, j) + 0.01);
  const double lb = design::verified::minEigenvalueLowerBound(I);
  // Any matrix in the box has λ_min ≥ 1 − ‖E‖₂ ≥ 1 − 0.04; the bound uses ‖E‖_F = 0.04.
  EXPECT_LE(lb, 1.0 - 0.04 + 1e-12);
  EXPECT_GE(lb, 1.0 - 0.04 - 1e-9);
}

TEST(VerifyLmi, DecreaseMarginBoundMatchesTheFloatingPointMargin) {
  // A contracting 3-state loop with its Lyapunov matrix: the proved margin is within rounding.
  MatrixXd A(3, 3), B(3, 1), K(1, 3);
  A << 1.0, 0.1, 0.0, 0.0, 1.0, 0.1, 0.0, 0.0, 1.0;
  B << 0.0, 0.0, 0.1;
  K << 2.0, 4.0, 3.5;
  const MatrixXd Phi = A - B * K;
  MatrixXd L = 0.1 * MatrixXd::Identity(3, 3), R = 0.01 * MatrixXd::Identity(1, 1);
  // P solves P = ΦᵀPΦ + 2(L + KᵀRK) (Lyapunov), so the margin is λ_min(L + KᵀRK) > 0.
  const MatrixXd Qd = 2.0 * (L + K.transpose() * R * K);
  MatrixXd P = Qd;
  MatrixXd term = Qd;
  for (int k = 0; k < 20000; ++k) {
    term = Phi.transpose() * term * Phi;
    P += term;
    if (term.norm() < 1e-18) break;
  }
  const double fp = design::decreaseMargin(A, B, K, P, P, L, R);
  const double lb = design::verified::decreaseMarginLowerBound(A, B, K, P, P, L, R);
  EXPECT_GT(fp, 0.0);
  EXPECT_LE(lb, fp);
  EXPECT_GE(lb, fp - 1e-9 * P.norm());
  // A penalty too small by a factor fails.
  EXPECT_LT(design::verified::decreaseMarginLowerBound(A, B, K, 0.2 * P, 0.2 * P, L, R), 0.0);
}

TEST(VerifyPolytope, ProvedBoxAndSupportBoundTheLpValues) {
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  design::GlpkLpSolver lp;
  for (int trial = 0; trial < 30; ++trial) {
    const int n = 2 + trial % 5;
    const int rr = 4 * n + trial;
    const int r = rr + 2 * n;  // random rows plus a far box (bounded for sure)
    MatrixXd H(r, n);
    for (int i = 0; i < rr; ++i)
      for (int j = 0; j < n; ++j) H(i, j) = g(rng);
    H.bottomRows(2 * n) << MatrixXd::Identity(n, n), -MatrixXd::Identity(n, n);
    VectorXd h = VectorXd::Constant(r, 1.0) + 0.1 * VectorXd::Random(r).cwiseAbs();
    h.tail(2 * n).setConstant(50.0);
    const core::HPolytope S(H, h);
    design::verified::VerifiedPolytope V(S);
    ASSERT_TRUE(V.ok()) << V.why();
    for (int k = 0; k < 20; ++k) {
      VectorXd c(n);
      for (int j = 0; j < n; ++j) c[j] = g(rng);
      const core::LpResult lr = lp.maximize(c, H, h);
      ASSERT_TRUE(lr.optimal());
      const double ub = V.supportUpper(c);
      EXPECT_GE(ub, lr.value - 1e-12);
      EXPECT_LE(ub, lr.value + 1e-8 * (1.0 + std::abs(lr.value)));
    }
    for (int j = 0; j < n; ++j) {
      EXPECT_GE(V.box().upper[j], lp.maximize(VectorXd::Unit(n, j), H, h).value - 1e-12);
      EXPECT_LE(V.box().lower[j], -lp.maximize(-VectorXd::Unit(n, j), H, h).value + 1e-12);
    }
  }
  // 0 outside and unbounded sets are refused, not bounded.
  MatrixXd H(1, 2);
  H << 1.0, 0.0;
  EXPECT_FALSE(design::verified::VerifiedPolytope(core::HPolytope(H, VectorXd::Constant(1, 1.0))).ok());
  EXPECT_FALSE(design::verified::VerifiedPolytope(core::HPolytope(H, VectorXd::Constant(1, -1.0))).ok());
}

// e⁺ = Φ e + w with Φ = T⁻¹ diag(0.5, 0.25) T and w ∈ T⁻¹[−1, 1]²... kept exact: Φ diagonal, W a
// box. The minimal RPI box is c = w / (1 − |φ|) = (2, 4/3·…): the set at the exact fixed point
// has slack 0 and is refused; 1e-9 below it is not RPI (slack −1e-9) and refused although the
// floating-point LP check with GLPK's tolerance calls it ≤ 1e-7; inflated by 1e-5 it is proved.
TEST(VerifyRpi, RejectsSetsAtOrBelowTheFixedPointThatTheToleranceCheckAccepts) {
  MatrixXd Phi = MatrixXd::Zero(2, 2);
  Phi(0, 0) = 0.5;
  Phi(1, 1) = -0.75;
  const core::Box W(VectorXd::Constant(2, -1.0), VectorXd::Constant(2, 1.0));
  VectorXd c(2);
  c << 2.0, 4.0;  // 1/(1 − 0.5), 1/(1 − 0.75): exact in binary
  const std::vector<std::vector<IMatrix>> loops = {{design::verified::toInterval(Phi)}};
  const std::vector<core::Box> Ws = {W};
  const double slack = 1e-6;

  const auto exact = design::verified::rpiCheck(boxPolytope(c), loops, Ws, slack);
  EXPECT_FALSE(exact.holds);
  EXPECT_NEAR(exact.worst_slack, 0.0, 1e-12);

  const VectorXd below = c * (1.0 - 1e-9);
  const auto perturbed = design::verified::rpiCheck(boxPolytope(below), loops, Ws, slack);
  EXPECT_FALSE(perturbed.holds);
  EXPECT_LT(perturbed.worst_slack, 0.0);
  design::GlpkLpSolver lp;
  const core::HPolytope Zb = boxPolytope(below);
  std::vector<VectorXd> wsup(1, VectorXd(Zb.rows()));
  for (Index j = 0; j < Zb.rows(); ++j) wsup[0][j] = W.support(Zb.H.row(j).transpose());
  const double tol_check = design::rpiViolation(Zb, {{Phi}}, wsup, lp);
  EXPECT_GT(tol_check, 0.0);
  EXPECT_LE(tol_check, 1e-7) << "a tolerance-1e-7 check would have accepted this set";

  const auto inflated = design::verified::rpiCheck(boxPolytope(c * (1.0 + 1e-5)), loops, Ws, slack);
  EXPECT_TRUE(inflated.holds) << inflated.worst_slack;
  EXPECT_GE(inflated.worst_slack, slack);
}

// The same in rotated coordinates (T orthogonal, non-trivial LP duals): the stored doubles of the
// rotated set sit at the exact fixed point up to rounding; the check refuses them and proves the
// set inflated by 1e-5.
TEST(VerifyRpi, RotatedFixedPointNeedsItsInflation) {
  std::mt19937 rng(11);
  const MatrixXd T = randomOrthogonal(3, rng);
  const VectorXd d = (VectorXd(3) << 0.5, -0.25, 0.8).finished();
  const MatrixXd Phi = T.transpose() * d.asDiagonal() * T;  // T e has diagonal dynamics
  // W = T⁻¹ [−1, 1]³ is not a box: use its bounding box in e-coordinates and Z = {|T e| ≤ c} with
  // c large enough for it; then check that (1 + 1e-5)·Z_exact-ish is proved and 0.999·Z is not.
  const core::Box W(VectorXd::Constant(3, -0.1), VectorXd::Constant(3, 0.1));
  VectorXd hw(3);
  for (int j = 0; j < 3; ++j) hw[j] = 0.1 * T.row(j).cwiseAbs().sum();
  VectorXd c(3);
  for (int j = 0; j < 3; ++j) c[j] = hw[j] / (1.0 - std::abs(d[j]));
  MatrixXd H(6, 3);
  H << T, -T;
  VectorXd h(6);
  h << c, c;
  const std::vector<std::vector<IMatrix>> loops = {{design::verified::toInterval(Phi)}};
  const auto at = design::verified::rpiCheck(core::HPolytope(H, h), loops, {W}, 1e-6);
  EXPECT_FALSE(at.holds);
  EXPECT_NEAR(at.worst_slack, 0.0, 1e-9);
  const auto up = design::verified::rpiCheck(core::HPolytope(H, h * (1.0 + 1e-5)), loops, {W}, 1e-6);
  EXPECT_TRUE(up.holds) << up.worst_slack << " at " << up.where;
  const auto down = design::verified::rpiCheck(core::HPolytope(H, h * 0.999), loops, {W}, 1e-6);
  EXPECT_FALSE(down.holds);
  EXPECT_LT(down.worst_slack, -1e-4);
}

// rpiCheckInflated (decision 151) against the loop of separate rpiCheck calls it replaces: the
// rotated fixed-point set with 14 implied rows more (20 rows: three blocks of the parallel check)
// and two loops per node. The first inflation that holds, its worst slack and where it is, and
// the check of Z itself when no inflation of the list is enough.
TEST(VerifyRpi, InflatedCheckAgreesWithTheSeparateChecks) {
  const RotatedCase rc = rotatedFixedPointCase();
  const MatrixXd& Phi = rc.Phi;
  const core::Box& W = rc.W;
  const core::HPolytope& Z = rc.Z;
  const MatrixXd& H = Z.H;
  const VectorXd& h = Z.h;
  const std::vector<std::vector<IMatrix>> loops = {
      {design::verified::toInterval(Phi), design::verified::toInterval(MatrixXd(0.9 * Phi))}};
  const std::vector<core::Box> Ws = {W};
  const std::vector<double> inflations = {1e-7, 1e-5, 1e-3};
  auto ref = design::verified::rpiCheck(Z, loops, Ws, 1e-6);
  double used = 0.0;
  for (double s : inflations) {
    if (ref.holds) break;
    const auto c2 = design::verified::rpiCheck(core::HPolytope(H, h * (1.0 + s)), loops, Ws, 1e-6);
    if (c2.holds) {
      ref = c2;
      used = s;
    }
  }
  ASSERT_EQ(used, 1e-5);  // 1e-7 is too little: the case tests the sweep, not only s = 0
  const auto got = design::verified::rpiCheckInflated(Z, loops, Ws, 1e-6, inflations);
  EXPECT_EQ(got.inflation, used);
  EXPECT_TRUE(got.check.holds);
  EXPECT_EQ(got.check.checks, ref.checks);
  EXPECT_NEAR(got.check.worst_slack, ref.worst_slack, 1e-12);
  EXPECT_EQ(got.check.where, ref.where);
  const auto none = design::verified::rpiCheckInflated(Z, loops, Ws, 1e-6, {1e-8});
  const auto at = design::verified::rpiCheck(Z, loops, Ws, 1e-6);
  EXPECT_FALSE(none.check.holds);
  EXPECT_EQ(none.inflation, 0.0);
  EXPECT_NEAR(none.check.worst_slack, at.worst_slack, 1e-12);
  EXPECT_EQ(none.check.where, at.where);
}

// The Z_x proof with the multipliers of the floating-point LP check (decision 173): the check's
// value is rpiViolation's; its multipliers, one list per query in the proof's order (row, node,
// loop; a duplicate loop gets its twin's), are dual certificates of the queries (Hᵀy = Φᵀh_r); the
// proof with them takes the same inflation and (to the LP residual) the same slack as with its own
// LPs; non-finite, negative and out-of-range entries are dropped; doubled multipliers (y ≥ 0 but
// far from optimal) make the proof fail; a list of another size falls back to the proof's own LPs.
TEST(VerifyRpi, CheckMultipliersGiveTheSameInflatedProof) {
  const RotatedCase rc = rotatedFixedPointCase();
  const MatrixXd& Phi = rc.Phi;
  const core::Box& W = rc.W;
  const core::HPolytope& Z = rc.Z;
  const std::vector<MatrixXd> dl = {Phi, MatrixXd(0.9 * Phi), Phi};  // the third duplicates the first
  std::vector<std::vector<IMatrix>> loops(1);
  for (const MatrixXd& L : dl) loops[0].push_back(design::verified::toInterval(L));
  const std::vector<core::Box> Ws = {W};
  VectorXd wz(Z.rows());
  for (Index r = 0; r < Z.rows(); ++r) wz[r] = W.support(Z.H.row(r).transpose());
  design::GlpkLpSolver lp1, lp2;
  design::detail::QueryMultipliers y;
  const double viol = design::detail::rpiViolationWithMultipliers(Z, {dl}, {wz}, lp1, y);
  EXPECT_EQ(viol, design::rpiViolation(Z, {dl}, {wz}, lp2));
  ASSERT_EQ(y.size(), 20u * 3u);
  expectDualCertificates(y, Z, dl);
  const std::vector<double> inflations = {1e-7, 1e-5, 1e-3};
  const auto ref = design::verified::rpiCheckInflated(Z, loops, Ws, 1e-6, inflations);
  ASSERT_EQ(ref.inflation, 1e-5);
  const auto got = design::detail::rpiCheckInflatedWith(Z, loops, Ws, 1e-6, inflations, y);
  EXPECT_TRUE(got.check.holds);
  EXPECT_EQ(got.inflation, ref.inflation);
  EXPECT_EQ(got.check.checks, ref.check.checks);
  EXPECT_NEAR(got.check.worst_slack, ref.check.worst_slack, 1e-9);
  ASSERT_EQ(got.multipliers.y.size(), y.size());
  auto bad = y;
  for (auto& l : bad) {
    l.emplace_back(0, std::numeric_limits<double>::quiet_NaN());
    l.emplace_back(1, -1.0);
    l.emplace_back(99, 1.0);
  }
  const auto dropped = design::detail::rpiCheckInflatedWith(Z, loops, Ws, 1e-6, inflations, bad);
  EXPECT_EQ(dropped.check.worst_slack, got.check.worst_slack);
  EXPECT_EQ(dropped.inflation, got.inflation);
  auto twice = y;
  for (auto& l : twice)
    for (auto& e : l) e.second *= 2.0;
  EXPECT_FALSE(design::detail::rpiCheckInflatedWith(Z, loops, Ws, 1e-6, inflations, twice).check.holds);
  const auto own = design::detail::rpiCheckInflatedWith(Z, loops, Ws, 1e-6, inflations, {});
  EXPECT_EQ(own.check.worst_slack, ref.check.worst_slack);
  EXPECT_EQ(own.inflation, ref.inflation);
}

// The check on an unnormalised set with row scales (decision 149): S = {diag(s) H e ≤ diag(s) h}
// with the rows of Z scaled by s (the template the policy iteration leaves in the basis cache),
// asked for Z's rows, gives Z's own violation (to rounding) and multipliers that certify Z's
// queries (Hᵀy = Φᵀh_r) and the same inflated proof as Z's own LPs; normalisedRowScales recovers
// s from S and its normalisation and refuses a set with a row removed or changed.
TEST(VerifyRpi, ScaledCheckOfTheUnnormalisedSetIsTheCheckOfTheNormalisedOne) {
  const RotatedCase rc = rotatedFixedPointCase();
  const core::HPolytope Z0(rc.Z.H, 1.1 * rc.Z.h);  // strictly inside: a negative violation
  // Z with unit rows exactly as removeRedundantRows normalises them, S = Z with rows scaled.
  VectorXd s(Z0.rows());
  for (Index r = 0; r < s.size(); ++r) s[r] = 0.5 + 0.37 * static_cast<double>(r % 7);
  MatrixXd HS = Z0.H;
  VectorXd hS = Z0.h;
  for (Index r = 0; r < s.size(); ++r) {
    HS.row(r) *= s[r];
    hS[r] *= s[r];
  }
  const core::HPolytope S(HS, hS);
  MatrixXd HZ = HS;
  VectorXd hZ = hS;
  for (Index r = 0; r < s.size(); ++r) {
    const double nrm = HS.row(r).norm();
    HZ.row(r) = HS.row(r) / nrm;
    hZ[r] = hS[r] / nrm;
  }
  const core::HPolytope Z(HZ, hZ);
  VectorXd got_s;
  ASSERT_TRUE(design::detail::normalisedRowScales(S, Z, got_s));
  for (Index r = 0; r < s.size(); ++r) EXPECT_NEAR(got_s[r], s[r] * Z0.H.row(r).norm(), 1e-12);
  const std::vector<MatrixXd> dl = {rc.Phi, MatrixXd(0.9 * rc.Phi)};
  VectorXd wS(S.rows()), wZ(Z.rows());
  for (Index r = 0; r < S.rows(); ++r) {
    wS[r] = rc.W.support(S.H.row(r).transpose());
    wZ[r] = rc.W.support(Z.H.row(r).transpose());
  }
  design::GlpkLpSolver lp1, lp2;
  design::detail::QueryMultipliers yS, yZ;
  const double vS = design::detail::rpiViolationWithMultipliers(S, {dl}, {wS}, lp1, yS, &got_s);
  const double vZ = design::detail::rpiViolationWithMultipliers(Z, {dl}, {wZ}, lp2, yZ);
  EXPECT_LT(vZ, 0.0);
  EXPECT_NEAR(vS, vZ, 1e-12);
  // Without the scales the value is S's own: a different number for the same set.
  EXPECT_GT(std::abs(design::detail::rpiViolationWithMultipliers(S, {dl}, {wS}, lp1, yZ) - vZ), 1e-6);
  yZ.clear();
  (void)design::detail::rpiViolationWithMultipliers(Z, {dl}, {wZ}, lp2, yZ);
  ASSERT_EQ(yS.size(), yZ.size());
  expectDualCertificates(yS, Z, dl);
  std::vector<std::vector<IMatrix>> loops(1);
  for (const MatrixXd& L : dl) loops[0].push_back(design::verified::toInterval(L));
  const std::vector<core::Box> Ws = {rc.W};
  const std::vector<double> inflations = {1e-7, 1e-5, 1e-3};
  const auto own = design::verified::rpiCheckInflated(Z, loops, Ws, 1e-6, inflations);
  const auto with = design::detail::rpiCheckInflatedWith(Z, loops, Ws, 1e-6, inflations, yS);
  EXPECT_TRUE(with.check.holds);
  EXPECT_EQ(with.inflation, own.inflation);
  EXPECT_NEAR(with.check.worst_slack, own.check.worst_slack, 1e-9);
  // A removed row, a changed offset: not a normalisation of S.
  const core::HPolytope fewer(HZ.topRows(HZ.rows() - 1), hZ.head(hZ.size() - 1));
  EXPECT_FALSE(design::detail::normalisedRowScales(S, fewer, got_s));
  VectorXd h2 = hZ;
  h2[3] *= 1.0 + 1e-15;
  EXPECT_FALSE(design::detail::normalisedRowScales(S, core::HPolytope(HZ, h2), got_s));
}

// invarianceCheck with the Z_x proof's multipliers (decision 161) on a family X(i) = α_i Z: the
// same verdicts, counts, places and (to the LP residual) slacks as with its own LPs, for a family
// that holds and one that does not; a hint whose multipliers are useless (all zero: the box
// alone) still refuses the failing family, and a hint for another number of loops is not used.
TEST(VerifyInvariance, TubeMultipliersGiveTheSameCheckOfAScaledTube) {
  std::mt19937 rng(21);
  const MatrixXd T = randomOrthogonal(3, rng);
  const VectorXd d = (VectorXd(3) << 0.5, -0.25, 0.8).finished();
  const MatrixXd Phi = T.transpose() * d.asDiagonal() * T;
  MatrixXd H(20, 3);
  VectorXd h(20);
  H.topRows(3) = T;
  H.middleRows(3, 3) = -T;
  h.head(6).setOnes();
  // cuts the corners of {|T e| <= 1}; Φ Z ⊆ 0.8 {|T e| <= 1} keeps it
  randomUnitRows(H, h, 6, rng, [&](const VectorXd& u) { return 0.9 * (T * u).lpNorm<1>(); });
  const core::HPolytope Z(H, h);
  using design::verified::toInterval;
  const std::vector<std::vector<IMatrix>> loops = {{toInterval(Phi), toInterval(MatrixXd(0.9 * Phi))},
                                                    {toInterval(MatrixXd(0.8 * Phi)), toInterval(MatrixXd(0.7 * Phi))}};
  const core::Box W(VectorXd::Constant(3, -1e-3), VectorXd::Constant(3, 1e-3));
  const auto rpi = design::verified::rpiCheckInflated(Z, loops, {W, W}, 1e-6, {});
  ASSERT_EQ(rpi.multipliers.y.size(), 20u * 4u);
  auto family = [&](double a0, double a1) {
    return std::vector<core::HPolytope>{core::HPolytope(H, a0 * h), core::HPolytope(H, a1 * h)};
  };
  const std::vector<std::vector<int>> succ = {{0, 1}, {1}};
  for (const auto& [a0, a1] : {std::pair{0.4, 0.5}, std::pair{0.5, 0.2}}) {
    const auto sets = family(a0, a1);
    const auto ref = design::verified::invarianceCheck(sets, loops, succ, 1e-6);
    const auto got = design::verified::invarianceCheck(sets, loops, succ, 1e-6, &rpi.multipliers);
    EXPECT_EQ(got.holds, ref.holds) << a0 << " " << a1;
    EXPECT_EQ(got.checks, ref.checks);
    EXPECT_NEAR(got.worst_slack, ref.worst_slack, 1e-9);
    EXPECT_EQ(got.where, ref.where);
    design::verified::SupportMultipliers zero = rpi.multipliers;
    for (auto& y : zero.y) y.clear();
    const auto loose = design::verified::invarianceCheck(sets, loops, succ, 1e-6, &zero);
    EXPECT_LE(loose.worst_slack, ref.worst_slack + 1e-12);
    if (!ref.holds) {
      EXPECT_FALSE(loose.holds);
    }
    design::verified::SupportMultipliers other = zero;
    other.loops_per_node = {3, 1};
    const auto unused = design::verified::invarianceCheck(sets, loops, succ, 1e-6, &other);
    EXPECT_EQ(unused.worst_slack, ref.worst_slack);
  }
  EXPECT_TRUE(design::verified::invarianceCheck(family(0.4, 0.5), loops, succ, 1e-6, &rpi.multipliers).holds);
  EXPECT_FALSE(design::verified::invarianceCheck(family(0.5, 0.2), loops, succ, 1e-6, &rpi.multipliers).holds);
}

TEST(VerifyInvariance, ContractiveSetProvedAndTouchingSetRefused) {
  MatrixXd Phi(2, 2);
  Phi << 0.6, 0.3, -0.2, 0.5;  // ‖Φ‖∞ = 0.9
  const std::vector<std::vector<IMatrix>> loops = {{design::verified::toInterval(Phi)}};
  const core::HPolytope X = boxPolytope(VectorXd::Ones(2));
  const auto ok = design::verified::invarianceCheck({X}, loops, {{0}}, 1e-6);
  EXPECT_TRUE(ok.holds);
  EXPECT_NEAR(ok.worst_slack, 0.1, 1e-9);
  MatrixXd Phi1(2, 2);
  Phi1 << 0.7, 0.3, -0.2, 0.5;  // row sum 1: touches the boundary
  const auto touch = design::verified::invarianceCheck({X}, {{design::verified::toInterval(Phi1)}}, {{0}}, 1e-6);
  EXPECT_FALSE(touch.holds);
  EXPECT_NEAR(touch.worst_slack, 0.0, 1e-12);
  // Containment with slack.
  EXPECT_TRUE(design::verified::containmentCheck(X, boxPolytope(VectorXd::Constant(2, 1.01)), 1e-6).holds);
  EXPECT_FALSE(design::verified::containmentCheck(X, boxPolytope(VectorXd::Constant(2, 1.0)), 1e-6).holds);
}
