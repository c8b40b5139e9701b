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
    s << "  tube-aware gains, contraction " << lam << ": " << d.lmi.solver_status << "; certificate of (9) "
      << (d.certified() ? "holds" : "FAILS") << " (margin " << d.certificate.worst.worst_margin << ")";
    if (d.lmi.tube_E.size() == nodes.size())
      s << ", ellipsoid scale s = " << d.lmi.tube_scale << " (sqrt " << std::sqrt(std::max(0.0, d.lmi.tube_scale))
        << " of dX per axis), sum tr P = " << trp;
    s << "\n";
    out.tried.push_back({lam, d.certified(), d.lmi.tube_scale, trp});
    if (d.certified() && d.lmi.tube_scale < best) {
      best = d.lmi.tube_scale;
      out.design = d;
      out.contraction = lam;
      out.found = true;
    }
  }
  if (!out.found) {
    s << "  no contraction gives certified tube-aware gains: LMI (9) alone is used\n";
    out.design = designLmi(nodes, base, backend);
  }
  out.summary = s.str();
  return out;
}

}  // namespace tubewalk::design
