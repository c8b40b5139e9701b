#pragma once
/// @file drone_fixture.hpp
/// Test data for the runtime before designs exist: the CrazyFlie hover linearisation, its LQR
/// gain and DARE terminal penalty, boxes for the tube sets, and a hover reference.
#include <Eigen/Dense>
#include <numeric>
#include <vector>

#include "tubewalk/core/crazyflie.hpp"
#include "tubewalk/core/design_artifact.hpp"
#include "tubewalk/core/discretization.hpp"
#include "tubewalk/core/reference.hpp"

namespace tubewalk::test {

struct Lqr {
  Eigen::MatrixXd P;  ///< DARE solution, n×n
  Eigen::MatrixXd K;  ///< u = −K x, m×n
  int iterations = 0;
  bool converged = false;
};

/// Discrete algebraic Riccati equation P = Q + AᵀPA − AᵀPB (R + BᵀPB)⁻¹ BᵀPA by value
/// iteration from P = Q (converges for stabilisable (A, B) and Q ≻ 0).
inline Lqr dare(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                int max_iterations = 200000, double tol = 1e-11) {
  Lqr r;
  r.P = Q;
  for (r.iterations = 0; r.iterations < max_iterations; ++r.iterations) {
    const Eigen::MatrixXd S = R + B.transpose() * r.P * B;
    const Eigen::MatrixXd K = S.ldlt().solve(B.transpose() * r.P * A);
    const Eigen::MatrixXd Pn = Q + A.transpose() * r.P * (A - B * K);
    const Eigen::MatrixXd Ps = 0.5 * (Pn + Pn.transpose());
    const double change = (Ps - r.P).norm() / std::max(1.0, Ps.norm());
    r.P = Ps;
    r.K = K;
    if (change < tol) {
      r.converged = true;
      break;
    }
  }
  r.K = (R + B.transpose() * r.P * B).ldlt().solve(B.transpose() * r.P * A);
  return r;
}

inline constexpr double kSampleTime = 0.04;

inline Eigen::VectorXd hoverInput() {
  Eigen::VectorXd u(2);
  u << core::CrazyflieLongitudinal().hoverThrust(), 0.0;
  return u;
}

/// Euler Jacobians of the drone at hover (the design's map).
inline void hoverJacobians(Eigen::MatrixXd& A, Eigen::MatrixXd& B) {
  auto model = std::make_shared<core::CrazyflieLongitudinal>();
  core::Discretization d;
  d.sample_time = kSampleTime;
  core::DiscreteModel map(model, d);
  map.jacobians(Eigen::VectorXd::Zero(6), hoverInput(), A, B);
}

inline Eigen::MatrixXd stageL() { return Eigen::VectorXd((Eigen::VectorXd(6) << 10, 10, 1, 1, 1, 1).finished()).asDiagonal(); }
inline Eigen::MatrixXd stageR() { return Eigen::VectorXd((Eigen::VectorXd(2) << 100, 1).finished()).asDiagonal(); }

/// Box bounds of the test sets: ΔX half-widths, Z_x half-widths, U.
inline Eigen::VectorXd stateErrorBound() { return (Eigen::VectorXd(6) << 0.5, 0.5, 0.3, 1.0, 1.0, 1.0).finished(); }
inline Eigen::VectorXd tubeBound() { return (Eigen::VectorXd(6) << 0.01, 0.01, 0.005, 0.02, 0.02, 0.01).finished(); }

/// A drone design built from LQR: `node_count` nodes with ids 0..node_count−1, chain successors
/// N⁺(i) = {i, i+1} (the last only itself), every node with the hover LQR gain and DARE penalty
/// scaled by (1 + 0.1·id) (so tests can tell the nodes' P apart), box sets when `with_sets`.
inline core::DesignArtifact lqrArtifact(int node_count = 1, bool with_sets = true,
                                        core::TerminalMode terminal = core::TerminalMode::kNone) {
  Eigen::MatrixXd A, B;
  hoverJacobians(A, B);
  const Lqr lqr = dare(A, B, stageL(), stageR());
  core::DesignArtifact d;
  d.model = "crazyflie_longitudinal";
  d.model_parameters = {{"mass", 0.034}, {"gravity", 9.81}, {"coriolis", 0.0}};
  d.sample_time = kSampleTime;
  d.discretization = "euler";
  d.substeps = 1;
  d.state_names = {"x", "z", "theta", "v_f", "v_u", "iz"};
  d.input_names = {"T", "omega"};
  d.angle_states = {false, false, true, false, false, false};
  d.scheduling_states = {2};
  d.scheduling_wrap = {true};
  d.feasible = true;
  d.mpc.horizon = 6;
  d.mpc.terminal = terminal;
  d.mpc.tube_start = with_sets ? core::TubeStart::kPolytope : core::TubeStart::kFixed;
  for (int i = 0; i < node_count; ++i) {
    core::NodeDesign nd;
    nd.id = i;
    nd.successors = i + 1 < node_count ? std::vector<int>{i, i + 1} : std::vector<int>{i};
    nd.theta = Eigen::VectorXd::Zero(1);  // one entry per scheduling state (the reader demands it)
    nd.x_center = Eigen::VectorXd::Zero(6);
    nd.u_center = hoverInput();
    nd.K = lqr.K;
    nd.P = (1.0 + 0.1 * i) * lqr.P;
    nd.A = A;
    nd.B = B;
    nd.L = stageL();
    nd.R = stageR();
    if (terminal == core::TerminalMode::kSet) {
      // A generous box (a stand-in for X_f in plumbing tests; not claimed invariant).
      nd.terminal_set = core::HPolytope::fromBox(core::Box::symmetric(stateErrorBound()));
    }
    d.nodes.push_back(nd);
  }
  if (with_sets) {
    const Eigen::VectorXd ex = stateErrorBound();
    const Eigen::VectorXd ez = tubeBound();
    d.sets.computed = true;
    d.sets.certified = false;
    d.sets.rpi = core::HPolytope::fromBox(core::Box::symmetric(ez));
    d.sets.state_constraints = core::HPolytope::fromBox(core::Box::symmetric(ex));
    d.sets.tightened_state = core::HPolytope::fromBox(core::Box::symmetric(ex - ez));
    Eigen::VectorXd lo(2), hi(2);
    lo << 0.0, -3.0;
    hi << 0.6, 3.0;
    d.sets.input_limits = core::Box(lo, hi);
    // max over K Z_x of |K_j z|: Σ_i |K_ji| ez_i, for lower and upper margins.
    const Eigen::VectorXd t = lqr.K.cwiseAbs() * ez;
    d.sets.input_tightening.resize(4);
    d.sets.input_tightening << t, t;
  }
  return d;
}

/// Turns a lqrArtifact with sets into a per-node-tube design (sets.tube = "per_node", decision
/// 131): node i's tube is the box (1 + 0.5 i) × tubeBound() (offsets on the rows of sets.rpi) and
/// its tightened box ΔX ⊖ Z_i, so tests can tell the nodes' boxes apart.
inline void makePerNodeTubes(core::DesignArtifact& d) {
  d.sets.tube = "per_node";
  for (std::size_t i = 0; i < d.nodes.size(); ++i) {
    const double f = 1.0 + 0.5 * static_cast<double>(i);
    d.nodes[i].tube_offsets = f * d.sets.rpi.h;
    d.nodes[i].tightened_state = core::HPolytope::fromBox(core::Box::symmetric(stateErrorBound() - f * tubeBound()));
  }
}

/// Hover at the origin for `samples` samples on the given walk (default: all node 0).
inline core::Reference hoverReference(int samples, std::vector<int> walk = {}) {
  core::Reference r;
  r.state_names = {"x", "z", "theta", "v_f", "v_u", "iz"};
  r.input_names = {"T", "omega"};
  if (walk.empty()) walk.assign(static_cast<std::size_t>(samples), 0);
  for (int k = 0; k < samples; ++k) {
    r.t.push_back(k * kSampleTime);
    r.x.push_back(Eigen::VectorXd::Zero(6));
    r.u.push_back(hoverInput());
    r.node.push_back(walk[static_cast<std::size_t>(k)]);
  }
  return r;
}

}  // namespace tubewalk::test
