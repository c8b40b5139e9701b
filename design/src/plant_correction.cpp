// Plant-consistent node polytopes: the design map's parametric Jacobians plus a fitted correction
// toward the plant's map (decision 106).
#include "tubewalk/design/plant_correction.hpp"

#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <random>

#include "tubewalk/core/assert.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/core/jacobian_correction.hpp"

namespace tubewalk::design {
namespace {

constexpr double kSumPad = 1e-13;  ///< widening of the interval sums, relative to their absolute sums

core::AffineJacobianParametrization parametrizationOf(const core::DiscreteModel& map) {
  auto par = map.continuous().affineJacobian();
  if (!par)
    throw InputError("design.plant_correction", "true",
                     "needs a model with an affine Jacobian parametrisation (" + map.continuous().name() + " has none)");
  return *par;
}

/// Interval hull [lo, hi] of every parameter over the box, from the model's sound group enclosure.
void parameterRanges(const core::AffineJacobianParametrization& par, const core::Box& xs, const core::Box& us,
                     VectorXd& lo, VectorXd& hi) {
  lo = VectorXd::Constant(par.count(), std::numeric_limits<double>::infinity());
  hi = VectorXd::Constant(par.count(), -std::numeric_limits<double>::infinity());
  for (const auto& g : par.enclose(xs, us, core::ParameterEnclosureOptions{}))
    for (const auto& v : g.vertices)
      for (std::size_t c = 0; c < g.indices.size(); ++c) {
        const int i = g.indices[c];
        lo[i] = std::min(lo[i], v[static_cast<Index>(c)]);
        hi[i] = std::max(hi[i], v[static_cast<Index>(c)]);
      }
  TUBEWALK_DEMAND(lo.allFinite() && hi.allFinite(), "parameterRanges: every parameter in a group");
}

}  // namespace

MatrixXd fitPlantCorrection(const core::DiscreteModel& design_map, const core::DiscreteModel& plant,
                            const core::Box& states, const core::Box& inputs, int samples, std::uint64_t seed) {
  const auto par = parametrizationOf(design_map);
  const Index n = design_map.stateDim(), m = design_map.inputDim();
  const Index k = 1 + par.count() + m;
  TUBEWALK_DEMAND(samples >= 1, "fitPlantCorrection: samples >= 1");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  MatrixXd F(samples, k), Y(samples, n * (n + m));
  MatrixXd Ad, Bd, Ap, Bp;
  VectorXd x(n), u(m);
  for (int s = 0; s < samples; ++s) {
    for (Index i = 0; i < n; ++i) {
      const double lo = std::isfinite(states.lower[i]) ? states.lower[i] : 0.0;
      const double hi = std::isfinite(states.upper[i]) ? states.upper[i] : 0.0;
      x[i] = lo + uni(rng) * (hi - lo);
    }
    for (Index i = 0; i < m; ++i) u[i] = inputs.lower[i] + uni(rng) * (inputs.upper[i] - inputs.lower[i]);
    design_map.jacobians(x, u, Ad, Bd);
    plant.jacobians(x, u, Ap, Bp);
    F.row(s) = core::correctionFeatures(par, x, u).transpose();
    MatrixXd D(n, n + m);
    D << Ap - Ad, Bp - Bd;
    for (Index r = 0; r < n; ++r) Y.row(s).segment(r * (n + m), n + m) = D.row(r);
  }
  // Features are centred and scaled to [-1, 1] over the samples, and the fit is a ridge
  // regression: over a narrow cell features are nearly collinear (cos θ ≈ 1), and large
  // cancelling coefficients would make every interval enclosure of the correction wide.
  VectorXd centre = VectorXd::Zero(k), scale = VectorXd::Ones(k);
  for (Index j = 1; j < k; ++j) {
    const double lo = F.col(j).minCoeff(), hi = F.col(j).maxCoeff();
    centre[j] = 0.5 * (lo + hi);
    scale[j] = hi - lo > 1e-12 ? 0.5 * (hi - lo) : 0.0;
  }
  MatrixXd Fs = F;
  for (Index j = 1; j < k; ++j)
    Fs.col(j) = scale[j] > 0.0 ? VectorXd((F.col(j).array() - centre[j]) / scale[j]) : VectorXd::Zero(samples);
  MatrixXd G = Fs.transpose() * Fs;
  const double ridge = 1e-6 * static_cast<double>(samples);
  for (Index j = 1; j < k; ++j) G(j, j) += ridge;
  const MatrixXd cs = G.ldlt().solve(Fs.transpose() * Y);  // k × n(n+m), scaled features
  MatrixXd coef = cs;
  for (Index j = 1; j < k; ++j) {
    coef.row(j) = scale[j] > 0.0 ? Eigen::RowVectorXd(cs.row(j) / scale[j]) : Eigen::RowVectorXd::Zero(cs.cols());
    coef.row(0) -= coef.row(j) * centre[j];
  }
  MatrixXd C(k * n, n + m);
  for (Index j = 0; j < k; ++j)
    for (Index r = 0; r < n; ++r) C.row(j * n + r) = coef.row(j).segment(r * (n + m), n + m);
  // Coefficients below 1e-14 of the largest are rounding noise of entries that do not vary.
  const double big = C.cwiseAbs().maxCoeff();
  for (Index i = 0; i < C.rows(); ++i)
    for (Index c = 0; c < C.cols(); ++c)
      if (std::abs(C(i, c)) <= 1e-14 * big) C(i, c) = 0.0;
  return C;
}

void applyPlantCorrection(JacobianEnclosure& e, const core::DiscreteModel& design_map, const MatrixXd& C,
                          const core::Box& inputs, const VectorXd& x_center, const VectorXd& u_center) {
  TUBEWALK_DEMAND(e.method == "parametric", "applyPlantCorrection: a parametric enclosure");
  const auto par = parametrizationOf(design_map);
  const Index n = design_map.stateDim(), m = design_map.inputDim(), p = par.count();
  TUBEWALK_DEMAND(C.rows() == (1 + p + m) * n && C.cols() == n + m, "applyPlantCorrection: C size");
  const double ts = design_map.sampleTime();
  const MatrixXd I = MatrixXd::Identity(n, n);
  // Inputs that enter the correction, with a non-degenerate range: their corners are vertices.
  std::vector<Index> corner_inputs;
  for (Index k = 0; k < m; ++k)
    if (inputs.upper[k] > inputs.lower[k] && C.middleRows((1 + p + k) * n, n).cwiseAbs().maxCoeff() > 0.0)
      corner_inputs.push_back(k);
  const std::size_t corners = std::size_t{1} << corner_inputs.size();
  e.ldi.vertices.clear();
  VectorXd phi(1 + p + m);
  for (const VectorXd& theta : parameterVertices(e.groups, static_cast<int>(p))) {
    MatrixXd Ac, Bc;
    par.jacobians(theta, Ac, Bc);
    for (std::size_t corner = 0; corner < corners; ++corner) {
      VectorXd u = 0.5 * (inputs.lower + inputs.upper);
      for (std::size_t b = 0; b < corner_inputs.size(); ++b) {
        const Index k = corner_inputs[b];
        u[k] = (corner >> b) & 1U ? inputs.upper[k] : inputs.lower[k];
      }
      phi.head(1).setOnes();
      phi.segment(1, p) = theta;
      phi.tail(m) = u;
      const MatrixXd D = core::correctionAt(C, phi, n);
      e.ldi.vertices.push_back({I + ts * Ac + D.leftCols(n), ts * Bc + D.rightCols(m)});
    }
  }
  e.ldi.correction = C;
  design_map.jacobians(x_center, u_center, e.ldi.A_nominal, e.ldi.B_nominal);
  core::applyJacobianCorrection(par, C, x_center, u_center, e.ldi.A_nominal, e.ldi.B_nominal);
  e.method = "parametric+plant correction";
}

void correctionBounds(const core::DiscreteModel& design_map, const MatrixXd& C, const core::Box& xs,
                      const core::Box& us, MatrixXd& lo, MatrixXd& hi, int terms) {
  const auto par = parametrizationOf(design_map);
  const Index n = design_map.stateDim(), m = design_map.inputDim(), p = par.count();
  TUBEWALK_DEMAND(C.rows() == (1 + p + m) * n && C.cols() == n + m, "correctionBounds: C size");
  VectorXd plo, phi_hi;
  parameterRanges(par, xs, us, plo, phi_hi);
  VectorXd flo = VectorXd::Ones(1 + p + m), fhi = VectorXd::Ones(1 + p + m);
  flo.segment(1, p) = plo;
  fhi.segment(1, p) = phi_hi;
  flo.tail(m) = us.lower;
  fhi.tail(m) = us.upper;
  lo = MatrixXd::Zero(n, n + m);
  hi = MatrixXd::Zero(n, n + m);
  MatrixXd mag = MatrixXd::Zero(n, n + m);
  // Centred form: Σ φ_j C_j = Σ φ̂_j C_j + Σ (φ_j − φ̂_j) C_j with φ̂ the midpoints of the feature
  // ranges: the first sum is a point matrix, the second an interval of radius Σ r_j |C_j| (tight
  // where a plain interval sum would add up large terms of opposite signs).
  for (Index j = 0; j < flo.size(); ++j) {
    const int kind = j == 0 ? kCorrectionConstant : j <= p ? kCorrectionParameters : kCorrectionInputs;
    if ((terms & kind) == 0) continue;
    const MatrixXd Cj = C.middleRows(j * n, n);
    const double mid = 0.5 * (flo[j] + fhi[j]);
    const double rad = std::max(fhi[j] - mid, mid - flo[j]);
    for (Index r = 0; r < n; ++r)
      for (Index c = 0; c < n + m; ++c) {
        const double v = mid * Cj(r, c), w = rad * std::abs(Cj(r, c));
        lo(r, c) += v - w;
        hi(r, c) += v + w;
        mag(r, c) += std::abs(v) + w;
      }
  }
  lo -= kSumPad * mag;
  hi += kSumPad * mag;
  lo.array() -= 1e-300;
  hi.array() += 1e-300;
}

}  // namespace tubewalk::design
