// Local model-mismatch bound, change of the discretisation error, and the extrapolated outer
// certificate of the template RPI iteration (decision 41).
#include <gtest/gtest.h>

#include <memory>
#include <random>
#include <string>

#include "sets_test_util.hpp"
#include "tubewalk/core/model_registry.hpp"
#include "tubewalk/design/lp_glpk.hpp"
#include "tubewalk/design/tube_sets.hpp"

using namespace tubewalk;

namespace {

std::shared_ptr<const core::ContinuousModel> drone() {
  return std::shared_ptr<const core::ContinuousModel>(core::makeModel("crazyflie_longitudinal", {}));
}

core::Box box6(std::initializer_list<double> lo, std::initializer_list<double> hi) {
  return core::Box(Eigen::Map<const VectorXd>(lo.begin(), 6), Eigen::Map<const VectorXd>(hi.begin(), 6));
}

// Reference box of cell 0 of the 8-cell ring (θ ∈ [−π/8, π/8]) with |v| ≤ 0.15, positions at 0.
const core::Box kRef = box6({0, 0, -0.3927, -0.15, -0.15, 0}, {0, 0, 0.3927, 0.15, 0.15, 0});
const core::Box kDX = core::Box::symmetric((VectorXd(6) << 0.3, 0.2, 0.1, 0.1, 0.1, 0.2).finished());
const core::Box kU(Eigen::Vector2d(0.0, -3.0), Eigen::Vector2d(0.6, 3.0));

/// J̄ = ∫₀¹ J(ξ_r + s Δ) ds by composite Simpson (smooth trigonometric integrand).
MatrixXd meanJacobian(const core::DiscreteModel& f, const VectorXd& xr, const VectorXd& ur, const VectorXd& x,
                      const VectorXd& u) {
  const int K = 64;
  MatrixXd J = MatrixXd::Zero(6, 8), A, B;
  for (int k = 0; k <= K; ++k) {
    const double s = static_cast<double>(k) / K;
    f.jacobians(xr + s * (x - xr), ur + s * (u - ur), A, B);
    const double w = (k == 0 || k == K) ? 1.0 : (k % 2 ? 4.0 : 2.0);
    J.leftCols(6) += w * A;
    J.rightCols(2) += w * B;
  }
  return J / (3.0 * K);
}

}  // namespace

TEST(SetsMismatch, LocalBoundContainsMonteCarloSamplesAndBeatsTheCellVertexBound) {
  const core::DiscreteModel f(drone(), core::Discretization{core::DiscretizationMethod::kEuler, 1, 0.04});
  const core::Box Ubar(kU.lower - kU.upper, kU.upper - kU.lower);
  design::LocalMismatchInfo info;
  const core::Box W = design::localModelMismatchBox(f, kRef, kU, kDX, kU, kDX, Ubar, 20000, &info);
  EXPECT_GT(info.boxes, 1);
  EXPECT_GT(info.pieces[2], 1);  // θ is split
  EXPECT_EQ(info.pieces[0], 1);  // x is not a coordinate the Jacobian depends on
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  auto draw = [&](const core::Box& b) {
    VectorXd v(b.dim());
    for (Index i = 0; i < b.dim(); ++i) v[i] = b.lower[i] + uni(rng) * (b.upper[i] - b.lower[i]);
    return v;
  };
  VectorXd reach = VectorXd::Zero(6);
  for (int s = 0; s < 4000; ++s) {
    const VectorXd xr = draw(kRef), ur = draw(kU), x = xr + draw(kDX), u = draw(kU);
    MatrixXd Ar, Br;
    f.jacobians(xr, ur, Ar, Br);
    const MatrixXd D = meanJacobian(f, xr, ur, x, u) - (MatrixXd(6, 8) << Ar, Br).finished();
    // x̄, ū at random corners (the bound is attained at corners).
    VectorXd xi(8);
    for (Index i = 0; i < 6; ++i) xi[i] = uni(rng) < 0.5 ? kDX.lower[i] : kDX.upper[i];
    for (Index i = 0; i < 2; ++i) xi[6 + i] = uni(rng) < 0.5 ? Ubar.lower[i] : Ubar.upper[i];
    const VectorXd w = D * xi;
    for (Index r = 0; r < 6; ++r) {
      ASSERT_LE(w[r], W.upper[r] + 1e-10) << "row " << r << " sample " << s;
      ASSERT_GE(w[r], W.lower[r] - 1e-10) << "row " << r << " sample " << s;
      reach[r] = std::max(reach[r], std::abs(w[r]));
    }
  }
  // Not absurdly loose on the dominant row (v_u: T_s g (sin θ̄ − sin θ_r) θ̄): the samples reach
  // a fair share of the bound.
  EXPECT_GT(reach[4], 0.25 * W.upper[4]);
  // The cell-wide vertex bound of the same cell is far larger: vertices of the θ-column entries
  // over θ ∈ cell ⊕ ΔX_θ. Compare with the interval width over the whole region, first order in
  // the cell width.
  const core::Box region = box6({-0.3, -0.2, -0.4927, -0.25, -0.25, -0.2}, {0.3, 0.2, 0.4927, 0.25, 0.25, 0.2});
  const double cell_width_bound = 0.04 * 9.81 * (std::sin(region.upper[2]) - std::sin(region.lower[2])) * 0.1;
  EXPECT_LT(W.upper[4], 0.25 * cell_width_bound);
}

TEST(SetsMismatch, LocalBoundIsZeroWithoutDeviation) {
  const core::DiscreteModel f(drone(), core::Discretization{core::DiscretizationMethod::kEuler, 1, 0.04});
  const core::Box point = box6({0, 0, 0.2, 0.05, -0.02, 0}, {0, 0, 0.2, 0.05, -0.02, 0});
  const core::Box zero6(VectorXd::Zero(6), VectorXd::Zero(6));
  const core::Box Ubar = core::Box::symmetric(Eigen::Vector2d(0.6, 6.0));
  const core::Box W = design::localModelMismatchBox(f, point, kU, zero6, kU, kDX, Ubar);
  EXPECT_LT(std::max(W.upper.maxCoeff(), -W.lower.minCoeff()), 1e-12);
}

TEST(SetsMismatch, DiscretisationErrorChangeIsZeroForTheSameMapAndShrinksWithTheDeviation) {
  const auto m = drone();
  const core::DiscreteModel euler(m, core::Discretization{core::DiscretizationMethod::kEuler, 1, 0.04});
  const core::DiscreteModel rk4(m, core::Discretization{core::DiscretizationMethod::kRk4, 4, 0.04});
  const core::Box Uref(Eigen::Vector2d(0.28, -0.3), Eigen::Vector2d(0.38, 0.3));
  const core::Box dU = core::Box::symmetric(Eigen::Vector2d(0.05, 0.5));
  const std::vector<bool> angles{false, false, true, false, false, false};
  const core::Box same = design::sampledDiscretizationErrorChange(euler, euler, kRef, Uref, kDX, dU, kU, 500, 3, angles);
  EXPECT_EQ(same.upper.cwiseAbs().maxCoeff() + same.lower.cwiseAbs().maxCoeff(), 0.0);
  const core::Box full = design::sampledDiscretizationErrorChange(rk4, euler, kRef, Uref, kDX, dU, kU, 4000, 3, angles);
  const core::Box half = design::sampledDiscretizationErrorChange(
      rk4, euler, kRef, Uref, core::Box(0.5 * kDX.lower, 0.5 * kDX.upper), core::Box(0.5 * dU.lower, 0.5 * dU.upper), kU,
      4000, 3, angles);
  const double wf = full.width().maxCoeff(), wh = half.width().maxCoeff();
  EXPECT_GT(wf, 1e-4);       // Euler and RK4 differ at T_s = 0.04
  EXPECT_LT(wh, 0.7 * wf);   // first order in the deviation (the error itself would not shrink)
  EXPECT_GT(wh, 0.3 * wf);
}

namespace {

/// GLPK behind the plain core::LpSolver interface: templateRpi sees no GlpkLpSolver, so it has no
/// LP multipliers and cannot try policy iteration (only the fixed point and its extrapolation).
class PlainGlpk final : public core::LpSolver {
 public:
  core::LpResult maximize(const VectorXd& c, const MatrixXd& A, const VectorXd& b) override {
    return glpk_.maximize(c, A, b);
  }
  [[nodiscard]] std::string name() const override { return "glpk (plain)"; }

 private:
  design::GlpkLpSolver glpk_;
};

}  // namespace

TEST(SetsMismatch, SlowLoopIsCertifiedByTheExtrapolatedOuterBound) {
  // A slow loop (eigenvalues 0.995 and 0.9): the increasing iteration needs thousands of steps
  // before the inflation applies (τ < min h_W); the extrapolated outer bound certifies early. For
  // this nonnegative Φ the box-template fixed point is the minimal RPI support: c = (I − Φ)⁻¹ w.
  // Without multipliers (PlainGlpk) the extrapolation must do it; with GlpkLpSolver policy
  // iteration is tried first (iteration 10, decision 48) and must certify a set as tight.
  Eigen::Matrix2d Phi;
  Phi << 0.995, 0.1, 0.0, 0.9;
  const core::Box W = core::Box::symmetric(Eigen::Vector2d(1.0, 0.5));
  MatrixXd T = design::templateDirections(2, {}, {}, {});
  std::vector<VectorXd> ws(1, VectorXd(T.rows()));
  for (Index j = 0; j < T.rows(); ++j) ws[0][j] = W.support(T.row(j).transpose());
  design::GlpkLpSolver lp;
  PlainGlpk plain;
  for (const bool with_duals : {false, true}) {
    SCOPED_TRACE(with_duals ? "GlpkLpSolver" : "plain LpSolver");
    const design::RpiResult res =
        with_duals ? design::templateRpi(T, {{MatrixXd(Phi)}}, ws, 120, 0.05, lp)
                   : design::templateRpi(T, {{MatrixXd(Phi)}}, ws, 120, 0.05, plain);
    ASSERT_TRUE(res.certified) << res.message;
    if (!with_duals) {
      EXPECT_NE(res.method.find("extrapolated"), std::string::npos) << res.method;
    }
    EXPECT_LE(design::rpiViolation(res.set, {{MatrixXd(Phi)}}, ws, lp), 0.0);
    // Contains the minimal RPI set (support Σ_k h_W((Φᵀ)ᵏ d)) and is not much larger in ±e_1.
    for (int sign : {1, -1}) {
      VectorXd d = sign * Eigen::Vector2d(1, 0), dk = d;
      double mrpi = 0.0;
      for (int k = 0; k < 20000; ++k, dk = Phi.transpose() * dk) mrpi += W.support(dk);
      const core::LpResult s = res.set.support(d, lp);
      ASSERT_TRUE(s.optimal());
      EXPECT_GE(s.value, mrpi * (1 - 1e-9));
      EXPECT_LE(s.value, 1.5 * mrpi);
      EXPECT_NEAR(mrpi, 300.0, 1e-6);
    }
  }
}
