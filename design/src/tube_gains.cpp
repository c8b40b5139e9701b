// Tube-aware gains (issue 13): LMI (9) with the invariant-ellipsoid blocks under each node's W,
// line-searched over the contraction λ.
#include <Eigen/Dense>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "tubewalk/design/design.hpp"
#include "tubewalk/design/tube_sets.hpp"

namespace tubewalk::design {

std::vector<VectorXd> nodeDisturbanceHalfWidths(const graph::Problem& problem, const std::vector<NodeLdi>& ldi) {
  const core::DiscreteModel dm(problem.model, problem.discretization);
  const core::DiscreteModel plant = makePlantFor(problem);
  const Index n = problem.model->stateDim(), m = problem.model->inputDim();
  std::vector<core::NodeDesign> nds;
  for (const NodeLdi& l : ldi) {
    const graph::Node& gn = problem.graph.node(l.id);
    core::NodeDesign nd;
    nd.id = gn.id;
    nd.region = gn.region;
    nd.input_region = gn.input_region;
    nd.u_center = gn.u_center;
    nd.K = MatrixXd::Zero(m, n);
    nd.P = MatrixXd::Identity(n, n);
    nds.push_back(std::move(nd));
  }
  TubeSetInput in = tubeSetInputFor(problem, ldi, nds);
  in.design_map = &dm;
  in.plant = &plant;
  graph::SetOptions so = problem.sets;
  so.disturbance_samples = 0;  // the sampled diagnostic is not needed here
  std::vector<VectorXd> w;
  for (std::size_t k = 0; k < ldi.size(); ++k) {
    NodeTubeReport r;
    computeNodeDisturbance(in, k, so, r);
    w.push_back(r.effective.lower.cwiseAbs().cwiseMax(r.effective.upper.cwiseAbs()));
  }
  return w;
}

namespace {

/// max over nodes and states of (Σ_k |Φ_i^k| w_i)_j / ΔX_j, Φ_i = A_nom,i − B_nom,i K_i: the
/// finite-sum lower bound of the minimal RPI box of each node's nominal loop under the box W_i,
/// relative to ΔX (infinite for a loop that does not contract within 20 000 terms).
double nominalTubeRatio(const std::vector<NodeLdi>& ldi, const std::vector<LmiNode>& nodes,
                        const std::vector<MatrixXd>& K, const std::vector<VectorXd>& w, const VectorXd& dx) {
  double worst = 0.0;
  for (std::size_t k = 0; k < nodes.size() && k < K.size(); ++k) {
    std::size_t li = ldi.size();
    for (std::size_t q = 0; q < ldi.size(); ++q)
      if (ldi[q].id == nodes[k].id) li = q;
    if (li == ldi.size() || li >= w.size() || !K[k].allFinite()) return std::numeric_limits<double>::infinity();
    const MatrixXd Phi = ldi[li].A_nominal - ldi[li].B_nominal * K[k];
    const Index n = Phi.rows();
    MatrixXd M = MatrixXd::Identity(n, n);
    VectorXd sum = VectorXd::Zero(n);
    bool settled = false;
    for (int t = 0; t < 20000 && !settled; ++t) {
      const VectorXd term = M.cwiseAbs() * w[li];
      sum += term;
      settled = term.maxCoeff() <= 1e-9 * std::max(sum.maxCoeff(), 1e-300);
      M = Phi * M;
    }
    if (!settled) return std::numeric_limits<double>::infinity();
    for (Index j = 0; j < n; ++j)
      if (dx[j] > 0.0) worst = std::max(worst, sum[j] / dx[j]);
  }
  return worst;
}

}  // namespace

TubeGainResult designTubeAwareLmi(const graph::Problem& problem, const std::vector<NodeLdi>& ldi,
                                  const std::vector<LmiNode>& nodes, const LmiOptions& base, SdpBackend& backend) {
  TubeGainResult out;
  const Index n = problem.model->stateDim(), m = problem.model->inputDim();
  TubeLmiOptions t;
  t.state_error = problem.bounds.state_error.size() == n ? VectorXd(problem.bounds.state_error.cwiseAbs())
                                                         : VectorXd::Ones(n);
  if (problem.bounds.input_error.size() == m) t.input_error = problem.bounds.input_error.cwiseAbs();
  t.disturbance = nodeDisturbanceHalfWidths(problem, ldi);
  std::ostringstream s;
  s << std::setprecision(4);
  double best = std::numeric_limits<double>::infinity();
  for (double lam : problem.design.tube_contractions) {
    t.contraction = lam;
    LmiDesign d;
    d.lmi = solveTubeGains(nodes, base, t, backend);
    if (d.lmi.solved_point) {
      d.certificate = checkCertificate(nodes, d.lmi.K, d.lmi.P);
    } else {
      d.certificate.worst.holds = false;
      d.certificate.worst.worst_margin = -std::numeric_limits<double>::infinity();
      d.certificate.node_margin.assign(nodes.size(), -std::numeric_limits<double>::infinity());
    }
    double trp = 0.0;
    for (const MatrixXd& P : d.lmi.P) trp += P.trace();
    const double ratio = d.certified() ? nominalTubeRatio(ldi, nodes, d.lmi.K, t.disturbance, t.state_error)
                                       : std::numeric_limits<double>::infinity();
    s << "  tube-aware gains, contraction " << lam << ": " << d.lmi.solver_status << "; certificate of (9) "
      << (d.certified() ? "holds" : "FAILS") << " (margin " << d.certificate.worst.worst_margin << ")";
    if (d.lmi.tube_E.size() == nodes.size())
      s << ", ellipsoid scale s = " << d.lmi.tube_scale << " (sqrt " << std::sqrt(std::max(0.0, d.lmi.tube_scale))
        << " of dX per axis), sum tr P = " << trp;
    if (d.certified()) s << ", nominal minimal-RPI bound / dX " << ratio;
    s << "\n";
    out.tried.push_back({lam, d.certified(), d.lmi.tube_scale, trp, ratio});
    // The smallest tube wins (decision 130): the ellipsoid's common scale s is the SDP's
    // objective, but its axes are not the polytopic tube's; the proxy is the tube's lower bound.
    if (d.certified() && ratio < best) {
      best = ratio;
      out.design = d;
      out.contraction = lam;
      out.found = true;
    }
  }
  // The gains of LMI (9) alone compete on the same proxy: the option never makes the tube worse.
  LmiDesign plain = designLmi(nodes, base, backend);
  double plain_trp = 0.0;
  for (const MatrixXd& P : plain.lmi.P) plain_trp += P.trace();
  out.lmi9_tube_ratio = plain.certified() ? nominalTubeRatio(ldi, nodes, plain.lmi.K, t.disturbance, t.state_error)
                                          : std::numeric_limits<double>::infinity();
  s << "  LMI (9) alone: certificate " << (plain.certified() ? "holds" : "FAILS") << ", sum tr P = " << plain_trp
    << ", nominal minimal-RPI bound / dX " << out.lmi9_tube_ratio << "\n";
  if (!out.found || !(best < out.lmi9_tube_ratio)) {
    s << (out.found ? "  no contraction gives a smaller tube bound than LMI (9): LMI (9) alone is used\n"
                    : "  no contraction gives certified tube-aware gains: LMI (9) alone is used\n");
    out.found = false;
    out.design = std::move(plain);
  }
  out.summary = s.str();
  return out;
}

}  // namespace tubewalk::design
