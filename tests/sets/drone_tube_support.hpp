#pragma once
/// @file drone_tube_support.hpp
/// Shared by the drone tube-set tests: design a problem file of examples/problems (LMI only) and
/// compute its tube sets with GLPK; sample points of a polytope; normalised polytope violation.
#include <cstdlib>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "tubewalk/core/jacobian_correction.hpp"
#include "tubewalk/design/design.hpp"
#include "tubewalk/design/lp_glpk.hpp"
#include "tubewalk/design/tube_sets.hpp"

namespace tubewalk::test {

/// A designed problem with its tube sets (the models live on the heap, so `in` stays valid when
/// the case is moved).
struct DroneTubeCase {
  graph::Problem prob;
  design::DesignResult dr;
  design::TubeSetInput in;
  std::shared_ptr<core::DiscreteModel> map, plant;
  design::TubeSetResult sets;
};

/// examples/problems/<file> (or an absolute path): LMI design (no sets), then computeTubeSets on the design map and
/// the problem's plant with GLPK.
/// `edit` (optional) changes the loaded problem first (e.g. sets.tube, a rate bound).
inline DroneTubeCase designDroneTube(const std::string& file, const std::function<void(graph::Problem&)>& edit = {}) {
  DroneTubeCase c;
  c.prob = graph::loadProblem(!file.empty() && file.front() == '/' ? file
                                                                   : std::string(TUBEWALK_SOURCE_DIR) + "/examples/problems/" + file);
  if (edit) edit(c.prob);
  design::DesignRunOptions ro;
  ro.compute_sets = false;
  c.dr = design::designProblem(c.prob, ro);
  c.in = design::tubeSetInputFor(c.prob, c.dr.ldi, c.dr.artifact.nodes);
  c.map = std::make_shared<core::DiscreteModel>(c.prob.model, c.prob.discretization);
  c.plant = std::make_shared<core::DiscreteModel>(design::makePlantFor(c.prob));
  c.in.design_map = c.map.get();
  c.in.plant = c.plant.get();
  design::GlpkLpSolver lp;
  c.sets = design::computeTubeSets(c.in, c.prob.sets, lp);
  return c;
}

/// Points of a polytope: convex combinations of LP support points (all inside by convexity);
/// one in five is a support point itself (on the boundary).
class PolytopeSampler {
 public:
  PolytopeSampler(const core::HPolytope& S, int directions, unsigned seed) : rng_(seed) {
    design::GlpkLpSolver lp;
    std::normal_distribution<double> g(0.0, 1.0);
    for (int k = 0; k < directions; ++k) {
      Eigen::VectorXd d(S.dim());
      for (Eigen::Index i = 0; i < d.size(); ++i) d[i] = g(rng_);
      if (k < 2 * S.dim()) d = (k % 2 ? -1.0 : 1.0) * Eigen::VectorXd::Unit(S.dim(), k / 2);
      const core::LpResult r = S.support(d, lp);
      if (r.optimal()) points_.push_back(r.x);
    }
  }
  Eigen::VectorXd draw() {
    std::uniform_int_distribution<std::size_t> pick(0, points_.size() - 1);
    std::exponential_distribution<double> ex(1.0);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    if (uni(rng_) < 0.2) return points_[pick(rng_)];
    Eigen::VectorXd x = Eigen::VectorXd::Zero(points_.front().size());
    double sum = 0.0;
    for (int k = 0; k < 4; ++k) {
      const double w = ex(rng_);
      x += w * points_[pick(rng_)];
      sum += w;
    }
    return x / sum;
  }
  [[nodiscard]] std::size_t size() const { return points_.size(); }

 private:
  std::mt19937 rng_;
  std::vector<Eigen::VectorXd> points_;
};

/// max_r (H_r x − h_r) / ‖H_r‖: ≤ 0 inside.
inline double violation(const core::HPolytope& S, const Eigen::VectorXd& x) {
  double worst = -1e300;
  for (Eigen::Index r = 0; r < S.rows(); ++r)
    worst = std::max(worst, (S.H.row(r).dot(x) - S.h[r]) / S.H.row(r).norm());
  return worst;
}

/// Worst relative invariance slack min (g_r − h_{X_f(i)}(Φᵀ f_r)) / |g_r| of the terminal sets over
/// random closed loops Φ = A − B K_i the QP can meet at node i, for every successor j and row
/// (f_r, g_r) of X_f(j): with `mixtures` random convex combinations of the node's vertex loops,
/// otherwise the prediction Jacobians (design map, plus the node's plant correction) at random reference points (x_ref in the
/// node's reference region, u_ref in its input region). ≥ 0: invariant for those loops.
inline double worstTerminalSlack(const DroneTubeCase& c, const std::vector<core::HPolytope>& sets, int samples,
                                 unsigned seed, bool mixtures) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::exponential_distribution<double> ex(1.0);
  design::GlpkLpSolver lp;
  double worst = 1e300;
  const std::size_t N = c.in.nodes.size();
  for (std::size_t i = 0; i < N; ++i) {
    const auto& nd = c.in.nodes[i];
    const core::Box R = nd.reference_region.dim() > 0 ? nd.reference_region : design::referenceRegion(nd.region, c.in.state_error);
    for (int s = 0; s < samples; ++s) {
      Eigen::MatrixXd Phi;
      if (mixtures) {
        Phi = Eigen::MatrixXd::Zero(nd.K.cols(), nd.K.cols());
        double sum = 0.0;
        for (const auto& v : nd.ldi.vertices) {
          const double w = ex(rng);
          Phi += w * (v.A - v.B * nd.K);
          sum += w;
        }
        Phi /= sum;
      } else {
        Eigen::VectorXd x(R.dim()), u(nd.input_region.dim());
        for (Eigen::Index k = 0; k < x.size(); ++k) x[k] = R.lower[k] + uni(rng) * (R.upper[k] - R.lower[k]);
        for (Eigen::Index k = 0; k < u.size(); ++k)
          u[k] = nd.input_region.lower[k] + uni(rng) * (nd.input_region.upper[k] - nd.input_region.lower[k]);
        Eigen::MatrixXd A, B;
        c.map->jacobians(x, u, A, B);
        if (nd.ldi.correction.size() > 0)  // the QP's prediction: with the node's plant correction
          core::applyJacobianCorrection(*c.map->continuous().affineJacobian(), nd.ldi.correction, x, u, A, B);
        Phi = A - B * nd.K;
      }
      for (int jid : nd.successors)
        for (std::size_t j = 0; j < N; ++j) {
          if (c.in.nodes[j].ldi.id != jid) continue;
          const core::HPolytope& Xj = sets[j];
          const Eigen::VectorXd v = lp.maximizeBatch(Xj.H * Phi, sets[i].H, sets[i].h);
          for (Eigen::Index r = 0; r < v.size(); ++r)
            worst = std::min(worst, (Xj.h[r] - v[r]) / std::max(std::abs(Xj.h[r]), 1e-12));
        }
    }
  }
  return worst;
}

/// Sample count of the terminal-set family tests: TUBEWALK_XF_SAMPLES or the default.
inline int terminalSamples(int def) {
  const char* e = std::getenv("TUBEWALK_XF_SAMPLES");
  return e != nullptr && std::atoi(e) > 0 ? std::atoi(e) : def;
}

inline std::vector<core::HPolytope> terminalSets(const design::TubeSetResult& r) {
  std::vector<core::HPolytope> out;
  for (const auto& n : r.nodes) out.push_back(n.terminal_set);
  return out;
}

/// One random step of the drone's error loop for the Monte-Carlo checks of the tube tests: a
/// reference state in the node's cell (θ) and reference region (v_f, v_u), x, z, ∫z in fixed
/// ranges, u_ref within ±0.02 N of the node's hover thrust and ω in ±0.6 rad/s (as the missions),
/// a nominal state x̄ in the tightened box Xtb, a nominal input ū in Ut, a disturbance in D, and
/// the QP's prediction Jacobians (A, B) at the reference (with the node's plant correction C).
struct ErrorStep {
  Eigen::VectorXd xr, ur, xb, ub, d;
  Eigen::MatrixXd A, B;
};
template <class Uniform>
ErrorStep drawErrorStep(Uniform& in_, const core::Box& cell, const core::Box& R, const Eigen::VectorXd& uc,
                        const core::Box& Xtb, const core::Box& Ut, const core::Box& D, const core::DiscreteModel& map,
                        const Eigen::MatrixXd& C) {
  ErrorStep st;
  st.xr = Eigen::VectorXd::Zero(6);
  st.ur.resize(2);
  st.xb.resize(6);
  st.ub.resize(2);
  st.d.resize(6);
  st.xr[0] = in_(-1, 1);
  st.xr[1] = in_(-0.5, 0.5);
  st.xr[2] = in_(cell.lower[0], cell.upper[0]);
  st.xr[3] = in_(R.lower[3], R.upper[3]);
  st.xr[4] = in_(R.lower[4], R.upper[4]);
  st.xr[5] = in_(-0.2, 0.2);
  st.ur[0] = uc[0] + in_(-0.02, 0.02);
  st.ur[1] = in_(-0.6, 0.6);
  for (Eigen::Index k = 0; k < 6; ++k) st.xb[k] = in_(Xtb.lower[k], Xtb.upper[k]);
  for (Eigen::Index k = 0; k < 2; ++k) st.ub[k] = in_(Ut.lower[k], Ut.upper[k]);
  for (Eigen::Index k = 0; k < 6; ++k) st.d[k] = in_(D.lower[k], D.upper[k]);
  map.jacobians(st.xr, st.ur, st.A, st.B);
  if (C.size() > 0) core::applyJacobianCorrection(*map.continuous().affineJacobian(), C, st.xr, st.ur, st.A, st.B);
  return st;
}

}  // namespace tubewalk::test
