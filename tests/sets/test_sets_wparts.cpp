// Every part of W is a bound of the true one-step error of the RK4 plant (issue 13): random
// reference points, nominal deviations and disturbances; the residual of the prediction with the
// design map's Jacobian at the reference must lie in the sum of the parts, and removing any
// nonzero part must let samples out.
#include <gtest/gtest.h>
#include <sanitizer.hpp>

#include <iostream>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "tubewalk/design/design.hpp"
#include "tubewalk/core/jacobian_correction.hpp"
#include "tubewalk/design/jacobian_polytope.hpp"
#include "tubewalk/design/plant_correction.hpp"
#include "tubewalk/design/tube_sets.hpp"
#include "tubewalk/graph/problem.hpp"

using namespace tubewalk;

namespace {

constexpr int kSamples = 20000;
// Under ASan+UBSan the interval proofs of W ran ~15x slower (measured before decision 176 made
// the IntervalHessian heap-free for q <= 8; not measured since), and the three-node cases were
// the slowest tests of the stage (173 s and 252 s): there the three-node problem is checked on
// its centre node only (the side nodes 63 and 1 are mirror images through the same code paths);
// the Release run checks every node (decision 145).
constexpr std::size_t kThreeNodeCases = TUBEWALK_TEST_ASAN ? 1 : 3;
constexpr double kTol = 1e-12;  ///< rounding of the double evaluation of the residual

struct Case {
  graph::Problem prob;
  std::shared_ptr<core::DiscreteModel> map, plant;
  design::TubeSetInput in;
  design::NodeTubeReport rep;
};

/// Node `node` (index) of examples/problems/<file>: its Jacobian polytope and its W parts (no LMI
/// needed).
Case wParts(const std::string& file, bool corrected = false, std::size_t node = 0,
            const std::string& w_bound = "mean_value", int sub_boxes = 0) {
  Case c;
  c.prob = graph::loadProblem(std::string(TUBEWALK_SOURCE_DIR) + "/examples/problems/" + file);
  c.map = std::make_shared<core::DiscreteModel>(c.prob.model, c.prob.discretization);
  c.plant = std::make_shared<core::DiscreteModel>(design::makePlantFor(c.prob));
  const graph::Node& gn = c.prob.graph.nodes().at(node);
  auto e = design::encloseJacobians(*c.map, gn.region, gn.input_region, gn.x_center, gn.u_center,
                                    design::enclosureOptionsFor(c.prob));
  if (corrected) {  // as designProblem does with design.plant_correction (decision 106)
    const MatrixXd C = design::fitPlantCorrection(*c.map, *c.plant, gn.region, gn.input_region, 2000, 77 + gn.id);
    design::applyPlantCorrection(e, *c.map, C, gn.input_region, gn.x_center, gn.u_center);
  }
  core::NodeDesign nd;
  nd.id = gn.id;
  nd.region = gn.region;
  nd.input_region = gn.input_region;
  nd.u_center = gn.u_center;
  nd.K = MatrixXd::Zero(c.prob.model->inputDim(), c.prob.model->stateDim());
  nd.P = MatrixXd::Identity(c.prob.model->stateDim(), c.prob.model->stateDim());
  design::NodeLdi ldi = e.ldi;
  ldi.id = gn.id;
  c.in = design::tubeSetInputFor(c.prob, {ldi}, {nd});
  c.in.design_map = c.map.get();
  c.in.plant = c.plant.get();
  graph::SetOptions so = c.prob.sets;
  so.discretization_error = "proved";  // the shipped problem keeps the sampled one for its tube
  so.w_bound = w_bound;                // which decomposition of the linearisation error (decision 140)
  if (sub_boxes > 0) so.w_sub_boxes = sub_boxes;
  design::computeNodeDisturbance(c.in, 0, so, c.rep);
  return c;
}

struct Violations {
  long all = 0;               ///< ρ outside the sum of the parts
  std::vector<long> part;     ///< per part: its component outside the part
  std::vector<long> without;  ///< per part: its component outside {0} (the part removed)
  std::vector<double> reach;  ///< per part: max over samples and coordinates of |component| / bound
};

/// The true one-step error of the RK4 plant against the prediction with the design map's Jacobian
/// at the reference, ρ = [f_p(x_ref + x̄, u) + d − f_p(x_ref, u_ref)] − J_ref [x̄; u − u_ref], is
/// the sum of its three components, each of which one part bounds: d ∈ D; the change of the
/// discretisation error δ = f_p − f_d between the two points; the linearisation error of the
/// design map, f_d(x_ref + x̄, u) − f_d(x_ref, u_ref) − J_ref [x̄; u − u_ref] ∈ W_mm.
Violations check(const Case& c, unsigned seed) {
  const Index n = c.in.state_error.dim();
  const design::TubeNodeInput& nd = c.in.nodes.front();
  const MatrixXd& C = nd.ldi.correction;
  const bool corrected = C.size() > 0;
  const auto par = c.map->continuous().affineJacobian();
  core::Box R = design::referenceRegion(nd.region, c.in.state_error);
  for (Index j = 0; j < n; ++j)
    if (!std::isfinite(R.lower[j]) || !std::isfinite(R.upper[j])) R.lower[j] = R.upper[j] = 0.0;
  const core::Box& U = c.in.input_limits;
  const core::Box Unom = c.in.input_error;
  const VectorXd uc = nd.u_ref_range.center();
  const core::Box Uref((uc + Unom.lower).cwiseMax(U.lower), (uc + Unom.upper).cwiseMin(U.upper));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  // Uniform, with each coordinate at a corner with probability `corner` (extremes drive the errors).
  auto draw = [&](const core::Box& b, double corner) {
    VectorXd v(b.dim());
    for (Index i = 0; i < b.dim(); ++i) {
      const double t = uni(rng);
      v[i] = t < corner * 0.5 ? b.lower[i] : t < corner ? b.upper[i] : b.lower[i] + uni(rng) * (b.upper[i] - b.lower[i]);
    }
    return v;
  };
  const auto& parts = c.rep.w_parts;
  Violations out;
  out.part.assign(parts.size(), 0);
  out.without.assign(parts.size(), 0);
  out.reach.assign(parts.size(), 0.0);
  auto in = [&](const VectorXd& v, const VectorXd& lo, const VectorXd& hi) {
    return ((v - lo).array() >= -kTol).all() && ((hi - v).array() >= -kTol).all();
  };
  MatrixXd A, B;
  for (int s = 0; s < kSamples; ++s) {
    const VectorXd xr = draw(R, 0.3), ur = draw(Uref, 0.3);
    const VectorXd xb = draw(c.in.state_error, 0.3);
    const VectorXd ub = draw(Unom, 0.3);
    const VectorXd d = draw(c.in.disturbance, 0.5);
    const VectorXd u = (ur + ub).cwiseMax(U.lower).cwiseMin(U.upper);
    const VectorXd x = xr + xb;
    c.map->jacobians(xr, ur, A, B);
    if (corrected) core::applyJacobianCorrection(*par, C, xr, ur, A, B);
    const VectorXd pred = A * xb + B * (u - ur);
    const VectorXd rho = (c.plant->step(x, u) + d - c.plant->step(xr, ur)) - pred;
    VectorXd q_delta = (c.plant->step(x, u) - c.map->step(x, u)) - (c.plant->step(xr, ur) - c.map->step(xr, ur));
    VectorXd q_mm = (c.map->step(x, u) - c.map->step(xr, ur)) - pred;
    if (corrected) {
      // The corrected polytope holds the mean corrected Jacobian of the segment (Gauss-Legendre,
      // 8 nodes, exact to rounding for this smooth integrand); W holds the plant's remainder.
      static const double gx[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267, 0.9602898564975363};
      static const double gw[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
      const VectorXd du = u - ur;
      VectorXd mean_step = VectorXd::Zero(n);
      MatrixXd As, Bs;
      for (int q = 0; q < 8; ++q) {
        const double t = 0.5 * (1.0 + (q < 4 ? -gx[q] : gx[q - 4]));
        const double w = 0.5 * gw[q % 4];
        c.map->jacobians(xr + t * xb, ur + t * du, As, Bs);
        core::applyJacobianCorrection(*par, C, xr + t * xb, ur + t * du, As, Bs);
        mean_step += w * (As * xb + Bs * du);
      }
      q_delta = (c.plant->step(x, u) - c.plant->step(xr, ur)) - mean_step;
      q_mm = mean_step - pred;
    }
    // Second-order decomposition (decision 140): W = D ⊕ remainder, the remainder bounding
    // f_p(x, u) − f_p(x_ref, u_ref) − J_ref [x̄; u − u_ref] = ρ − d as a whole.
    const bool second_order = parts.size() == 2;
    const VectorXd comp[3] = {d, second_order ? VectorXd(rho - d) : q_delta, q_mm};
    VectorXd lo = VectorXd::Zero(n), hi = VectorXd::Zero(n);
    for (const auto& w : parts) {
      lo += w.box.lower;
      hi += w.box.upper;
    }
    if (!in(rho, lo, hi)) ++out.all;
    for (std::size_t k = 0; k < parts.size(); ++k) {
      if (!in(comp[k], parts[k].box.lower, parts[k].box.upper)) ++out.part[k];
      if (!in(comp[k], VectorXd::Zero(n), VectorXd::Zero(n))) ++out.without[k];
      for (Index j = 0; j < n; ++j) {
        const double bound = std::max(std::abs(parts[k].box.lower[j]), std::abs(parts[k].box.upper[j]));
        if (bound > 1e-9) out.reach[k] = std::max(out.reach[k], std::abs(comp[k][j]) / bound);
      }
    }
  }
  return out;
}

void expectSound(const Case& c, unsigned seed, double min_reach = 0.2, std::size_t parts = 3) {
  ASSERT_EQ(c.rep.w_parts.size(), parts);
  for (const auto& w : c.rep.w_parts)
    std::cout << "  " << design::toString(w.method) << " " << w.name << ": lower " << w.box.lower.transpose()
              << " upper " << w.box.upper.transpose() << "\n";
  for (const auto& w : c.rep.w_parts) EXPECT_NE(w.method, design::BoundMethod::kSampled) << w.name;
  const Violations v = check(c, seed);
  EXPECT_EQ(v.all, 0) << "true one-step errors outside W";
  for (std::size_t k = 0; k < c.rep.w_parts.size(); ++k) {
    const auto& w = c.rep.w_parts[k];
    std::cout << "  part '" << w.name << "': " << v.part[k] << " of " << kSamples << " outside, "
              << v.without[k] << " outside when removed, largest |component| / bound " << v.reach[k] << "\n";
    EXPECT_EQ(v.part[k], 0) << w.name;
    // Removing the part (bound {0}) lets its component out; and the bound is not vacuous.
    EXPECT_GT(v.without[k], kSamples / 2) << w.name;
    EXPECT_GT(v.reach[k], min_reach) << w.name;
  }
}

}  // namespace

TEST(SetsWParts, EveryPartIsProvedAndBoundsTheRk4PlantOneStepErrorEulerDesign) {
  const Case c = wParts("crazyflie_forward_tube.yaml");
  EXPECT_FALSE(design::sameDiscreteMap(*c.map, *c.plant));
  // The discretisation part is a real (nonzero) proved bound here, and at least the sampled one.
  const auto& dpart = c.rep.w_parts[1];
  EXPECT_EQ(dpart.method, design::BoundMethod::kProved);
  EXPECT_GT(dpart.box.upper.maxCoeff(), 0.0);
  for (Index j = 0; j < dpart.box.dim(); ++j) {
    EXPECT_LE(dpart.box.lower[j], c.rep.disturbance_sampled.lower[j] / 1.1 + kTol) << j;
    EXPECT_GE(dpart.box.upper[j], c.rep.disturbance_sampled.upper[j] / 1.1 - kTol) << j;
  }
  expectSound(c, 11);
}

TEST(SetsWParts, EveryPartIsProvedAndBoundsTheRk4PlantOneStepErrorWithPlantCorrection) {
  // Decision 106: the corrected polytope and prediction; W keeps the fit's remainder. The
  // remainder is an interval bound about 4 times the true one (dependency of the intervals),
  // hence the smaller non-vacuity floor; removing it still lets most samples out.
  const Case plain = wParts("crazyflie_forward_tube.yaml");
  const Case c = wParts("crazyflie_forward_tube.yaml", true);
  ASSERT_GT(c.in.nodes.front().ldi.correction.size(), 0);
  // The remainder is far below the uncorrected change where the plant's coupling is structural
  // (v_f: g cos(theta) T_s^2 / 2 per rad/s of omega error).
  const Index vf = 3;
  EXPECT_LT(c.rep.w_parts[1].box.upper[vf], 0.2 * plain.rep.w_parts[1].box.upper[vf]);
  expectSound(c, 12, 0.01);
}

TEST(SetsWParts, EveryPartIsProvedAndBoundsTheRk4PlantOneStepErrorOnEveryNodeOfTheThreeNodeProblem) {
  // The shipped three-node problem (crazyflie_forward_3nodes.yaml: plant correction, proved
  // discretisation part): each node's parts against 20 000 true one-step errors of the RK4 plant.
  for (std::size_t k = 0; k < kThreeNodeCases; ++k) {
    const Case c = wParts("crazyflie_forward_3nodes.yaml", true, k);
    SCOPED_TRACE("node " + std::to_string(c.in.nodes.front().ldi.id));
    ASSERT_TRUE(c.prob.design.plant_correction);
    ASSERT_EQ(c.prob.sets.discretization_error, "proved");
    ASSERT_GT(c.in.nodes.front().ldi.correction.size(), 0);
    expectSound(c, 21 + static_cast<unsigned>(k), 0.01);
  }
}

TEST(SetsWParts, ALargerSubBoxBudgetTightensTheRemainderOfACoarseCellAndStaysSound) {
  // Decision 187: on the paper's 8-cell graph (crazyflie_8cells_tube.yaml, node 1: pitch 0.39 to
  // 1.18 rad) the second-order remainder is dominated by the interval over-approximation of its
  // sub-boxes: sets.w_sub_boxes 40 000 instead of 4000 splits finer (18 432 sub-boxes instead of
  // 2 304) and cuts the remainder's v_f width from 0.0098 to 0.0025 (W with D: 0.0118 -> 0.0045),
  // and the tighter bound still holds for 20 000 true one-step errors of the RK4 plant. Below
  // 4000 nothing changes here (1000: the same v_f width), and the fine split takes about 30 s under
  // the sanitizers: not run there (the budget is one argument of code the other W tests run).
  if (TUBEWALK_TEST_ASAN) GTEST_SKIP() << "about 30 s under ASan+UBSan; Release runs it";
  const int low = 4000, high = 40000;
  const graph::Problem p = graph::loadProblem(std::string(TUBEWALK_SOURCE_DIR) + "/examples/problems/crazyflie_8cells_tube.yaml");
  EXPECT_EQ(p.sets.w_sub_boxes, 4000);  // the default
  std::size_t node1 = 0;
  while (p.graph.nodes().at(node1).id != 1) ++node1;
  const Case a = wParts("crazyflie_8cells_tube.yaml", true, node1, "second_order", low);
  const Case b = wParts("crazyflie_8cells_tube.yaml", true, node1, "second_order", high);
  ASSERT_EQ(a.rep.w_parts.size(), 2u);
  ASSERT_EQ(b.rep.w_parts.size(), 2u);
  const core::Box& wa = a.rep.w_parts[1].box;
  const core::Box& wb = b.rep.w_parts[1].box;
  const Index vf = 3;
  std::cout << "  node 1 remainder v_f: " << wa.upper[vf] << " (" << low << ") vs " << wb.upper[vf] << " (" << high << ")\n";
  EXPECT_LT(wb.upper[vf] - wb.lower[vf], 0.7 * (wa.upper[vf] - wa.lower[vf]));
  EXPECT_NE(a.rep.w_parts[1].detail, b.rep.w_parts[1].detail);  // the sub-box count is in the detail
  expectSound(b, 41, 0.2, 2);
}

TEST(SetsWParts, SameMapHasExactlyZeroDiscretisationPart) {
  auto model = std::shared_ptr<const core::ContinuousModel>(graph::loadProblem(
      std::string(TUBEWALK_SOURCE_DIR) + "/examples/problems/crazyflie_forward_tube.yaml").model);
  const core::DiscreteModel a(model, core::Discretization{core::DiscretizationMethod::kRk4, 10, 0.04});
  const core::DiscreteModel b(model, core::Discretization{core::DiscretizationMethod::kRk4, 10, 0.04});
  const core::DiscreteModel c(model, core::Discretization{core::DiscretizationMethod::kRk4, 4, 0.04});
  EXPECT_TRUE(design::sameDiscreteMap(a, b));
  EXPECT_FALSE(design::sameDiscreteMap(a, c));
  const core::Box X = core::Box::symmetric(VectorXd::Constant(6, 0.1));
  const core::Box U(Eigen::Vector2d(0.0, -3.0), Eigen::Vector2d(0.6, 3.0));
  const core::Box Ur(Eigen::Vector2d(0.3, -0.5), Eigen::Vector2d(0.35, 0.5));
  const core::Box dU = core::Box::symmetric(Eigen::Vector2d(0.05, 0.6));
  design::DiscretizationErrorInfo info;
  const core::Box z = design::provedDiscretizationErrorChange(a, b, X, Ur, X, dU, U, 100, &info);
  EXPECT_TRUE(info.same_map);
  EXPECT_EQ(z.upper.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(z.lower.cwiseAbs().maxCoeff(), 0.0);
  // RK4 x4 against RK4 x10: a nonzero proved bound that contains sampled changes.
  const core::Box w = design::provedDiscretizationErrorChange(c, a, X, Ur, X, dU, U, 100, &info);
  EXPECT_FALSE(info.same_map);
  const core::Box s = design::sampledDiscretizationErrorChange(c, a, X, Ur, X, dU, U, 2000, 3, {});
  for (Index j = 0; j < 6; ++j) {
    EXPECT_LE(w.lower[j], s.lower[j] / 1.1 + kTol) << j;
    EXPECT_GE(w.upper[j], s.upper[j] / 1.1 - kTol) << j;
  }
}

TEST(SetsWParts, SecondOrderRemainderIsProvedBoundsTheRk4PlantOneStepErrorAndBeatsTheMeanValuePair) {
  // Decision 131: W = D ⊕ (f_p(ξ+Δξ) − f_p(ξ) − J_ref Δξ), bounded by the fit residual at the
  // reference and the interval curvature of the plant. Each node of the three-node problem, and
  // the one-node tube problem with and without the plant correction: 0 of 20 000 true one-step
  // errors outside, most outside when the part is removed, the largest sampled error at least
  // 0.45 of the bound (it is within about 2× of the truth: 0.97 uncorrected, 0.51–0.54 corrected,
  // where the mean-value pair reached 0.01–0.2), and the bound smaller than the mean-value pair
  // (change ⊕ W_mm) in ΔX units: below 0.8 of it uncorrected (0.71 measured), 0.5 corrected (0.37).
  struct Item {
    const char* file;
    bool corrected;
    std::size_t node;
  };
  const std::vector<Item> items = {Item{"crazyflie_forward_tube.yaml", false, 0}, Item{"crazyflie_forward_tube.yaml", true, 0},
                                   Item{"crazyflie_forward_3nodes.yaml", true, 0}, Item{"crazyflie_forward_3nodes.yaml", true, 1},
                                   Item{"crazyflie_forward_3nodes.yaml", true, 2}};
  for (std::size_t i = 0; i < 2 + kThreeNodeCases; ++i) {
    const Item& it = items[i];
    const Case c = wParts(it.file, it.corrected, it.node, "auto");  // both decompositions, the smaller kept
    SCOPED_TRACE(std::string(it.file) + " node " + std::to_string(c.in.nodes.front().ldi.id) +
                 (it.corrected ? " corrected" : ""));
    ASSERT_EQ(c.rep.w_parts.size(), 2u);
    EXPECT_EQ(c.rep.w_parts[1].method, design::BoundMethod::kProved);
    std::cout << "  " << it.file << " node " << c.rep.id << ": second-order size " << c.rep.linearisation_score
              << " vs mean-value pair " << c.rep.mean_value_score << "\n";
    EXPECT_LT(c.rep.linearisation_score, (it.corrected ? 0.5 : 0.8) * c.rep.mean_value_score);
    expectSound(c, 31 + static_cast<unsigned>(it.node), 0.45, 2);
  }
}

namespace {
/// ẋ0 = x1 + √u, ẋ1 = x0² / (0.01 + u): ∂F/∂u has no bound where u reaches 0.
class RootModel final : public core::ModelBase<RootModel> {
 public:
  [[nodiscard]] std::string name() const override { return "test_root_input"; }
  [[nodiscard]] const std::vector<core::VariableInfo>& states() const override { return states_; }
  [[nodiscard]] const std::vector<core::VariableInfo>& inputs() const override { return inputs_; }
  [[nodiscard]] std::map<std::string, double> parameters() const override { return {}; }
  template <class S>
  void dynamics(const VectorX<S>& x, const VectorX<S>& u, VectorX<S>& xdot) const {
    using std::sqrt;
    xdot.resize(2);
    xdot[0] = x[1] + sqrt(u[0]);
    xdot[1] = x[0] * x[0] / (S(0.01) + u[0]);
  }

 private:
  std::vector<core::VariableInfo> states_{{"p", "m", false}, {"v", "m/s", false}};
  std::vector<core::VariableInfo> inputs_{{"a", "", false}};
};
}  // namespace

// Decision 184: an enclosure entry without a bound (∂√u/∂u where u reaches 0) times a deviation
// end that is exactly 0 (no input_error: ū = 0) gave NaN in the double sums of the W bound, and
// std::min/max dropped the NaN ends from the hull: here every sub-box, so the "proved" remainder
// was the zero box. A NaN end now makes the hull unbounded: the bound is not finite (sound; the
// tube then reports it), and a finite bound must contain the true one-step errors.
TEST(SetsWParts, AnUnboundedEnclosureEntryNeverGivesAFiniteBoundThatMissesErrors) {
  const auto model = std::make_shared<RootModel>();
  const core::DiscreteModel euler(model, core::Discretization{core::DiscretizationMethod::kEuler, 1, 0.1});
  const core::DiscreteModel rk4(model, core::Discretization{core::DiscretizationMethod::kRk4, 4, 0.1});
  const core::Box X(Eigen::Vector2d(0.5, -0.2), Eigen::Vector2d(1.0, 0.2));
  const core::Box Ur(Eigen::Matrix<double, 1, 1>(0.0), Eigen::Matrix<double, 1, 1>(0.5));
  const core::Box dX = core::Box::symmetric(Eigen::Vector2d(0.1, 0.1));
  const core::Box dU(Eigen::Matrix<double, 1, 1>(0.0), Eigen::Matrix<double, 1, 1>(0.0));
  const core::Box U(Eigen::Matrix<double, 1, 1>(0.0), Eigen::Matrix<double, 1, 1>(1.0));
  design::LinearisationRemainderInfo info;
  const core::Box W = design::provedLinearisationRemainder(euler, rk4, X, Ur, dX, dU, U, 400, &info);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(0.0, 1.0);
  long outside = 0;
  for (int s = 0; s < 2000; ++s) {
    VectorXd x(2), e(2), u(1);
    x << 0.5 + 0.5 * ux(rng), -0.2 + 0.4 * ux(rng);
    u << 0.5 * ux(rng) + 1e-9;
    e << 0.1 * (2 * ux(rng) - 1), 0.1 * (2 * ux(rng) - 1);
    MatrixXd A, B;
    euler.jacobians(x, u, A, B);
    const VectorXd w = rk4.step(x + e, u) - rk4.step(x, u) - A * e;  // Δu = 0
    for (Index j = 0; j < 2; ++j) outside += w[j] < W.lower[j] - kTol || w[j] > W.upper[j] + kTol ? 1 : 0;
  }
  EXPECT_EQ(outside, 0) << "W " << W.lower.transpose() << " / " << W.upper.transpose() << " finite " << info.finite;
  EXPECT_EQ(info.finite, W.lower.allFinite() && W.upper.allFinite());
}
