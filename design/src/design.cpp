#include "tubewalk/design/design.hpp"
#include "tubewalk/design/plant_correction.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <optional>
#include <sstream>

#include "tubewalk/core/budget.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/core/expression_model.hpp"
#include "tubewalk/design/lp_glpk.hpp"
#include "tubewalk/design/tube_sets.hpp"
#include "tubewalk/design/verify.hpp"

namespace tubewalk::design {
namespace {

std::vector<LmiNode> restrict(const std::vector<LmiNode>& all, const std::map<int, std::vector<int>>& succ) {
  std::vector<LmiNode> out;
  for (const auto& nd : all) {
    const auto it = succ.find(nd.id);
    if (it == succ.end()) continue;
    LmiNode c = nd;
    c.successors = it->second;
    out.push_back(std::move(c));
  }
  return out;
}

std::string fmt(double v, int prec = 3) {
  std::ostringstream s;
  s << std::setprecision(prec) << v;
  return s.str();
}

core::CertificationLink link(std::string name, std::string method, bool holds, double margin, std::string detail) {
  core::CertificationLink l;
  l.name = std::move(name);
  l.method = std::move(method);
  l.holds = holds;
  l.margin = margin;
  l.detail = std::move(detail);
  return l;
}

double maxWidth(const core::Box& b) {
  double w = 0.0;
  for (Index i = 0; i < b.dim(); ++i) w = std::max(w, b.upper[i] - b.lower[i]);
  return w;
}

/// Proved lower bound of the worst decrease margin over every (k, j, vertex) of the design.
double provedLmiMargin(const std::vector<LmiNode>& nodes, const std::vector<core::NodeDesign>& designs, std::string* where) {
  double worst = std::numeric_limits<double>::infinity();
  std::map<int, std::size_t> pos;
  for (std::size_t k = 0; k < designs.size(); ++k) pos[designs[k].id] = k;
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    const core::NodeDesign& dk = designs[k];
    if (dk.K.size() == 0 || dk.P.size() == 0) return -std::numeric_limits<double>::infinity();
    for (int j : nodes[k].successors) {
      const core::NodeDesign& dj = designs[pos.at(j)];
      for (std::size_t v = 0; v < nodes[k].vertices.size(); ++v) {
        const auto& vert = nodes[k].vertices[v];
        const double lb = verified::decreaseMarginLowerBound(vert.A, vert.B, dk.K, dk.P, dj.P, nodes[k].L, nodes[k].R);
        if (lb < worst) {
          worst = lb;
          if (where) *where = "node " + std::to_string(dk.id) + " -> " + std::to_string(j) + ", vertex " + std::to_string(v);
        }
      }
    }
  }
  return worst;
}

/// Budget of one phase: the problem's phase limit (0: none) and what remains of the active outer
/// budget (the CLI's --time-limit), whichever ends first; progress goes to the outer sink.
/// `limit_text` names the limit that bounds the phase (for the reason given when it runs out).
std::unique_ptr<core::Budget> phaseBudget(double phase_limit, const std::string& field, std::string& limit_text) {
  const core::Budget* outer = core::activeBudget();
  double lim = phase_limit > 0.0 ? phase_limit : 0.0;
  limit_text = lim > 0.0 ? field + " = " + fmt(lim) + " s" : "";
  if (outer != nullptr && outer->limited()) {
    const double rem = std::max(1e-3, outer->limit() - outer->elapsed());
    if (!(lim > 0.0) || rem < lim) {
      lim = rem;
      limit_text = "the time limit of " + fmt(outer->limit()) + " s";
    }
  }
  core::Budget::Sink sink;
  if (outer != nullptr) sink = [outer](const std::string& line) { outer->progress(line); };
  return std::make_unique<core::Budget>(lim, std::move(sink));
}

}  // namespace

core::CertificationReport certificationReport(const DesignResult& r, const TubeSetResult* ts) {
  core::CertificationReport rep;
  const core::DesignArtifact& a = r.artifact;
  // 1. The model family: every node's Jacobian polytope encloses the discrete Jacobians over its region.
  {
    bool ok = !r.reports.empty();
    int outside = 0, samples = 0;
    std::string methods;
    for (const NodeReport& n : r.reports) {
      ok = ok && n.samples.ok();
      outside += n.samples.outside;
      samples += n.samples.samples;
      if (methods.find(n.enclosure) == std::string::npos) methods += (methods.empty() ? "" : ", ") + n.enclosure;
    }
    rep.links.push_back(link("Jacobian polytopes (model family)", "proved", ok, 0.0,
                             methods + " enclosure in interval arithmetic with outward rounding; diagnostic sample check " +
                                 std::to_string(outside) + "/" + std::to_string(samples) + " outside"));
  }
  // 2. LMI (9): the decrease certificate re-proved in interval arithmetic.
  {
    std::string where;
    const double lb = a.feasible ? provedLmiMargin(r.lmi_nodes, a.nodes, &where) : -1.0;
    rep.links.push_back(link("LMI decrease (9)", "proved", a.feasible && lb > 0.0, std::isfinite(lb) ? lb : -1.0,
                             "proved lower bound of min lambda_min(P_k - Phi'P_j Phi - L_k - K'R K) over every node, successor "
                             "and vertex (floating-point margin " + fmt(a.certificate.worst_margin, 4) + ")" +
                                 (where.empty() ? "" : ", worst at " + where)));
  }
  if (ts == nullptr) {
    rep.links.push_back(link("tube sets (W, Z_x, tightening, X_f)", "not computed", false, 0.0,
                             "designed without tube sets: no robust constraint satisfaction or recursive feasibility"));
    rep.close();
    return rep;
  }
  // 3. W per part (worst node), each with the method computeNodeDisturbance recorded (decision 55).
  {
    std::vector<std::string> names;
    std::vector<double> width;
    std::vector<std::string> method, detail;
    // By name: nodes may bound their linearisation error by different decompositions (decision 140).
    for (const NodeTubeReport& n : ts->nodes)
      for (const WPart& w : n.w_parts) {
        std::size_t k = static_cast<std::size_t>(std::find(names.begin(), names.end(), w.name) - names.begin());
        if (k == names.size()) {
          names.push_back(w.name);
          width.push_back(0.0);
          method.push_back(toString(w.method));
          detail.push_back(w.detail);
        }
        width[k] = std::max(width[k], maxWidth(w.box));
        if (w.method == BoundMethod::kSampled) method[k] = "sampled";
      }
    for (std::size_t k = 0; k < names.size(); ++k) {
      std::string d = detail[k] + " (largest width)";
      if (method[k] == "proved" && (names[k].rfind("W_mm", 0) == 0 || names[k].rfind("linearisation", 0) == 0))
        d += "; widened by " + fmt(ts->proof.w_inflation_rel) + " relative + " + fmt(ts->proof.w_inflation_abs) +
             " absolute in every proof";
      rep.links.push_back(link("W: " + names[k], method[k], true, width[k], d));
    }
  }
  // 4. Z_x.
  const bool per_node_tube = ts->sets.tube == "per_node";
  rep.links.push_back(link(per_node_tube ? "Z_i robust positive invariance along every edge (per-node tubes)"
                                         : "Z_x robust positive invariance",
                           "proved", ts->proof.rpi.holds, ts->proof.rpi.worst_slack,
                           (per_node_tube ? "worst relative slack of h_Zi(Phi't) + h_Wi(t) <= c_j over " : "worst relative slack of h_Z(Phi't) + h_W(t) <= c over ") +
                               std::to_string(ts->proof.rpi.checks) +
                               (per_node_tube ? " rows x edges (i, j) x vertices (required " : " rows x nodes x vertices (required ") +
                               fmt(ts->proof.slack_required) + ", set inflated by " +
                               fmt(ts->proof.rpi_inflation) + "); outward-rounded LP duality, interval closed loops" +
                               (ts->proof.rpi.where.empty() ? "" : "; worst at " + ts->proof.rpi.where)));
  // 5. Tightening.
  {
    const bool ok = ts->status != TubeSetStatus::kInfeasible && ts->proof.rpi.holds;
    rep.links.push_back(link("tightening dX-, dU-", "proved", ok, ts->proof.slack_required,
                             "dX- = dX minus the proved outer box of Z_x, dU- margins = proved upper bounds of h_Z(+-K_j'), "
                             "each widened by the relative slack; rounded inward"));
  }
  // 6. X_f.
  {
    const bool all = ts->proof.terminal_all_vertices;
    rep.links.push_back(link("X_f invariance", all ? "proved" : "nominal-only", ts->proof.terminal.invariance.holds,
                             ts->proof.terminal.invariance.worst_slack,
                             std::string(all ? "every vertex loop of every node and edge" : "the nominal loops only (sets.terminal_all_vertices: false)") +
                                 "; " + ts->proof.terminal_method + "; worst relative slack over " +
                                 std::to_string(ts->proof.terminal.invariance.checks) + " rows" +
                                 (ts->proof.terminal.invariance.where.empty() ? "" : " at " + ts->proof.terminal.invariance.where)));
    rep.links.push_back(link("X_f admissibility", "proved", ts->proof.terminal.admissible.holds,
                             ts->proof.terminal.admissible.worst_slack,
                             "X_f(i) inside dX- and -K_i X_f(i) inside dU-_i; worst relative slack" +
                                 (ts->proof.terminal.admissible.where.empty() ? "" : " at " + ts->proof.terminal.admissible.where)));
  }
  // 7. The online problem uses these sets.
  {
    const bool set = a.mpc.terminal == core::TerminalMode::kSet;
    const bool poly = a.mpc.tube_start == core::TubeStart::kPolytope;
    rep.links.push_back(link("QP terminal and start constraints", set && poly ? "proved" : "not enforced", set && poly, 0.0,
                             std::string("terminal ") + core::toString(a.mpc.terminal) + ", tube start " +
                                 core::toString(a.mpc.tube_start) +
                                 (set && poly ? ": the QP constrains x_N to the stored X_f rows and dx - x_0 to the stored Z_x rows"
                                              : ": recursive feasibility needs terminal: set and tube_start: polytope")));
  }
  rep.close();
  return rep;
}

LmiDesign designLmi(const std::vector<LmiNode>& nodes, const LmiOptions& options, SdpBackend& backend) {
  LmiDesign d;
  d.lmi = solveLmi(nodes, options, backend);
  if (d.lmi.solved_point) {
    d.certificate = checkCertificate(nodes, d.lmi.K, d.lmi.P);
  } else {
    d.certificate.worst.holds = false;
    d.certificate.worst.worst_margin = -std::numeric_limits<double>::infinity();
    d.certificate.node_margin.assign(nodes.size(), -std::numeric_limits<double>::infinity());
  }
  return d;
}

Diagnosis diagnoseInfeasibility(const std::vector<LmiNode>& nodes, const LmiOptions& options, SdpBackend& backend) {
  Diagnosis dg;
  std::map<int, bool> alone_ok;
  for (const auto& nd : nodes) {
    core::checkBudget("the infeasibility diagnosis");
    core::reportProgress("diagnosis: node " + std::to_string(nd.id) + " alone");
    const auto d = designLmi(restrict(nodes, {{nd.id, {nd.id}}}), options, backend);
    ++dg.solves;
    alone_ok[nd.id] = d.certified();
    if (!d.certified()) {
      dg.infeasible_nodes.push_back(nd.id);
      dg.reasons.push_back("node " + std::to_string(nd.id) + " alone with its self-loop is not certifiable (" +
                           d.lmi.solver_status + ", worst margin " + fmt(d.certificate.worst.worst_margin) + ")");
    }
  }
  for (const auto& nd : nodes) {
    if (!alone_ok[nd.id]) continue;
    for (int j : nd.successors) {
      if (j == nd.id || !alone_ok.count(j) || !alone_ok[j]) continue;
      core::checkBudget("the infeasibility diagnosis");
      core::reportProgress("diagnosis: edge " + std::to_string(nd.id) + " -> " + std::to_string(j));
      const auto d = designLmi(restrict(nodes, {{nd.id, {nd.id, j}}, {j, {j}}}), options, backend);
      ++dg.solves;
      if (!d.certified()) {
        dg.infeasible_edges.emplace_back(nd.id, j);
        dg.reasons.push_back("edge " + std::to_string(nd.id) + " -> " + std::to_string(j) +
                             " (both nodes with self-loops) is not certifiable (" + d.lmi.solver_status +
                             ", worst margin " + fmt(d.certificate.worst.worst_margin) + ")");
      }
    }
  }
  if (dg.infeasible_nodes.empty() && dg.infeasible_edges.empty())
    dg.reasons.push_back("every node alone and every edge alone is certifiable; only the whole graph is not "
                         "(the combination of successors over-constrains the shared Q_j)");
  return dg;
}

LmiOptions lmiOptionsFor(const graph::Problem& problem) {
  const auto& d = problem.design;
  const int n = problem.model->stateDim(), m = problem.model->inputDim();
  LmiOptions o;
  o.epsilon = d.epsilon;
  o.gamma = d.gamma;
  o.common_q = d.common_q;
  o.objective = d.objective == graph::DesignObjective::kMinEigenvalue ? LmiObjective::kMinEigenvalue
                                                                      : LmiObjective::kTrace;
  o.sdp.max_iterations = d.max_iterations;
  if (d.scaling) {
    o.state_scale = d.state_scale.size() ? d.state_scale : VectorXd::Ones(n);
    if (d.input_scale.size()) {
      o.input_scale = d.input_scale;
    } else {
      o.input_scale = VectorXd::Zero(m);
      for (const auto& nd : problem.graph.nodes())
        for (int i = 0; i < m && i < nd.u_center.size(); ++i)
          o.input_scale[i] = std::max(o.input_scale[i], std::abs(nd.u_center[i]));
      for (int i = 0; i < m; ++i)
        if (!(o.input_scale[i] > 1e-12)) o.input_scale[i] = 1.0;
    }
  }
  return o;
}

JacobianEnclosureOptions enclosureOptionsFor(const graph::Problem& problem) {
  const auto& d = problem.design;
  JacobianEnclosureOptions o;
  switch (d.enclosure) {
    case graph::EnclosureMethod::kAuto: o.method = JacobianEnclosureMethod::kAuto; break;
    case graph::EnclosureMethod::kParametric: o.method = JacobianEnclosureMethod::kParametric; break;
    case graph::EnclosureMethod::kInterval: o.method = JacobianEnclosureMethod::kInterval; break;
  }
  o.parameters.max_piece = d.polygon_piece_deg * std::numbers::pi / 180.0;
  o.vertex_warning = d.vertex_warning;
  return o;
}

DesignResult designProblem(const graph::Problem& problem, const DesignRunOptions& run) {
  const auto t0 = std::chrono::steady_clock::now();
  auto log = [&run](const std::string& s) {
    if (run.log) {
      run.log(s);
    } else {
      core::reportProgress(s);
    }
  };
  if (!problem.model) throw InputError("model", "none", "the problem has no model");
  DesignResult res;
  const core::DiscreteModel dm(problem.model, problem.discretization);
  const auto enc = enclosureOptionsFor(problem);
  res.lmi_options = lmiOptionsFor(problem);
  if (run.common_q) res.lmi_options.common_q = *run.common_q;
  const int samples = run.sample_check.value_or(problem.design.sample_check);
  if (samples < 0) throw InputError("design.sample_check", std::to_string(samples), "must be >= 0");
  const bool diagnose = run.diagnose.value_or(problem.design.diagnose);

  auto& art = res.artifact;
  art.problem_hash = problem.hash;
  art.problem_file = problem.file;
  art.model = problem.model->name();
  for (const auto& [k, v] : problem.model->parameters()) art.model_parameters.emplace_back(k, v);
  // A YAML model travels with the artifact so that other processes can rebuild it.
  if (const auto* em = dynamic_cast<const core::ExpressionModel*>(problem.model.get()))
    art.model_definition = std::make_shared<const core::ModelDefinition>(em->definition());
  art.sample_time = problem.discretization.sample_time;
  art.discretization = core::toString(problem.discretization.method);
  art.substeps = problem.discretization.substeps;
  art.state_names = problem.model->stateNames();
  art.input_names = problem.model->inputNames();
  art.angle_states = problem.model->angleMask();
  art.scheduling_states = problem.graph.schedulingStates();
  for (const auto& c : problem.graph.coordinates()) art.scheduling_wrap.push_back(c.wrap);
  art.mpc = problem.mpc;

  // Budget of the LMI phase (polytopes, LMI, diagnosis): design.time_limit and the outer budget.
  std::string lmi_limit_text, sets_limit_text;
  const auto lmi_budget = phaseBudget(problem.design.time_limit, "design.time_limit", lmi_limit_text);
  std::optional<core::Budget::Scope> lmi_scope(std::in_place, *lmi_budget);
  const int node_count = static_cast<int>(problem.graph.nodes().size());
  auto stopText = [&](const std::string& phase, const std::string& limit_text, const std::string& certified,
                      const std::string& not_certified, const std::string& change) {
    std::string last = core::activeBudget() != nullptr ? core::activeBudget()->lastProgress() : std::string();
    return limit_text + " reached in " + phase + (last.empty() ? "" : " (last progress: " + last + ")") +
           "; certified: " + certified + "; not certified: " + not_certified + "; to change: " + change;
  };
  const std::string lmi_change =
      "raise --time-limit or design.time_limit, or use fewer nodes (partition.use), narrower bounds.jacobian_ranges "
      "or a smaller design.max_iterations";

  std::optional<core::DiscreteModel> plant_for_correction;
  // 1. Jacobian polytopes per node.
  log("design: Jacobian polytopes of " + std::to_string(node_count) + " nodes");
  for (const auto& nd : problem.graph.nodes()) {
    try {
      core::checkBudget("the Jacobian polytopes");
    } catch (const core::BudgetExceeded&) {
      res.time_limit_stop = stopText("the Jacobian polytopes (node " + std::to_string(nd.id) + ")", lmi_limit_text, "nothing",
                                     "the LMI (not started) and the tube sets", lmi_change);
      throw;
    }
    auto e = encloseJacobians(dm, nd.region, nd.input_region, nd.x_center, nd.u_center, enc);
    if (problem.design.plant_correction) {
      // Plant-consistent polytope (decision 106): the fitted correction toward the plant's map is
      // part of every vertex, of the nominal and of the QP's prediction; W keeps its remainder.
      if (e.method != "parametric")
        throw InputError("design.plant_correction", "true",
                         "needs the parametric enclosure (discretization euler with 1 substep and a model with an "
                         "affine Jacobian parametrisation); node " + std::to_string(nd.id) + " uses " + e.method);
      if (!plant_for_correction) plant_for_correction.emplace(makePlantFor(problem));
      const MatrixXd C = fitPlantCorrection(dm, *plant_for_correction, nd.region, nd.input_region, 2000, 77 + nd.id);
      applyPlantCorrection(e, dm, C, nd.input_region, nd.x_center, nd.u_center);
    }
    NodeReport rep;
    rep.id = nd.id;
    rep.enclosure = e.method;
    rep.vertices = static_cast<int>(e.ldi.vertices.size());
    for (const auto& g : e.groups) rep.group_descriptions.push_back(g.description);
    if (samples > 0) rep.samples = checkSampledJacobians(dm, e, nd.region, nd.input_region, samples, 1000 + nd.id);
    for (const auto& w : e.warnings) res.warnings.push_back("node " + std::to_string(nd.id) + ": " + w);
    if (!rep.samples.ok())
      res.warnings.push_back("node " + std::to_string(nd.id) + ": " + std::to_string(rep.samples.outside) +
                             " sampled Jacobians outside the polytope (worst violation " +
                             fmt(rep.samples.worst_violation) + ")");
    log("node " + std::to_string(nd.id) + ": " + e.method + " enclosure, " + std::to_string(rep.vertices) +
        " vertices, " + std::to_string(rep.samples.samples) + " samples checked, " +
        std::to_string(rep.samples.outside) + " outside");
    NodeLdi ldi = e.ldi;
    ldi.id = nd.id;
    LmiNode ln;
    ln.id = nd.id;
    ln.vertices = ldi.vertices;
    ln.successors = problem.graph.successors(nd.id);
    ln.L = nd.L;
    ln.R = nd.R;
    res.ldi.push_back(std::move(ldi));
    res.lmi_nodes.push_back(std::move(ln));
    res.reports.push_back(std::move(rep));
  }
  for (const auto& ln : res.lmi_nodes)
    if (ln.successors.empty())
      throw InputError("partition.edges", "node " + std::to_string(ln.id),
                       "every node needs at least one out-neighbour (a walk must be able to continue)");

  // 2. LMI (9) and 3. certificate.
  auto backend = makeCsdpBackend();
  {
    const auto comps = lmiComponents(res.lmi_nodes);
    log("design: LMI (9) on " + std::to_string(node_count) + " nodes, " + std::to_string(comps.size()) +
        " connected component" + (comps.size() == 1 ? "" : "s"));
  }
  res.lmi_options.sdp.label = "LMI";
  LmiDesign d;
  if (problem.design.tube_aware) {
    TubeGainResult tg = designTubeAwareLmi(problem, res.ldi, res.lmi_nodes, res.lmi_options, *backend);
    res.tube_gains_summary = tg.summary;
    res.gains = tg.found ? "tube-aware (contraction " + fmt(tg.contraction) + ")" : "LMI (9) (tube-aware: none certified with a smaller tube)";
    log("tube-aware gains:\n" + tg.summary);
    d = std::move(tg.design);
  } else {
    d = designLmi(res.lmi_nodes, res.lmi_options, *backend);
  }
  if (lmi_budget->expired())
    res.time_limit_stop = stopText("the LMI (9) solve", lmi_limit_text, "nothing (the SDP was stopped)",
                                   "the LMI certificate and the tube sets", lmi_change);
  log("design: certificate " + std::string(d.certified() ? "holds" : "FAILS") + ", worst margin " +
      fmt(d.certificate.worst.worst_margin));
  res.size = d.lmi.size;
  log("LMI: " + std::to_string(d.lmi.size.lmi_blocks) + " blocks of " + std::to_string(d.lmi.size.lmi_block_size) + ", " +
      std::to_string(d.lmi.size.variables) + " variables: " + d.lmi.solver_status);
  art.feasible = d.certified();
  art.objective = d.lmi.objective;
  art.objective_solver = d.lmi.objective_solver;
  art.objective_dual_bound = d.lmi.objective_dual_bound;
  art.lmi_min_block_eigenvalue = d.lmi.min_block_eigenvalue;
  art.solver = {d.lmi.solver, d.lmi.solver_status, d.lmi.iterations, d.lmi.seconds};
  art.certificate = d.certificate.worst;
  if (!std::isfinite(art.certificate.worst_margin)) {  // no usable solver point: JSON has no −∞
    art.certificate.worst_margin = -1.0;
  }

  // 4. Diagnosis.
  if (!art.feasible) {
    if (diagnose && res.time_limit_stop.empty()) {
      log("design: infeasibility diagnosis (each node alone, each edge alone)");
      Diagnosis dg;
      try {
        dg = diagnoseInfeasibility(res.lmi_nodes, res.lmi_options, *backend);
      } catch (const core::BudgetExceeded&) {
        res.time_limit_stop = stopText("the infeasibility diagnosis", lmi_limit_text, "nothing (the LMI is not certified)",
                                       "the LMI; the diagnosis is incomplete", lmi_change);
        dg.reasons.push_back("diagnosis stopped by the time limit");
      }
      art.infeasible_nodes = dg.infeasible_nodes;
      art.infeasible_edges = dg.infeasible_edges;
      std::string text;
      for (const auto& r : dg.reasons) {
        if (!text.empty()) text += '\n';
        text += r;
      }
      art.diagnosis = text;
    } else {
      art.diagnosis = res.time_limit_stop.empty() ? "not certified (" + d.lmi.solver_status + "); diagnosis disabled"
                                                  : res.time_limit_stop;
    }
  }

  // 5. Artifact nodes.
  const auto& gnodes = problem.graph.nodes();
  for (std::size_t k = 0; k < gnodes.size(); ++k) {
    const auto& gn = gnodes[k];
    core::NodeDesign nd;
    nd.id = gn.id;
    nd.theta = gn.theta;
    nd.cell = gn.cell;
    nd.successors = problem.graph.successors(gn.id);
    nd.region = gn.region;
    nd.input_region = gn.input_region;
    nd.x_center = gn.x_center;
    nd.u_center = gn.u_center;
    if (d.lmi.solved_point && d.lmi.K[k].allFinite() && d.lmi.P[k].allFinite()) {
      nd.K = d.lmi.K[k];
      nd.P = d.lmi.P[k];
    }
    nd.A = res.ldi[k].A_nominal;
    nd.B = res.ldi[k].B_nominal;
    nd.jacobian_correction = res.ldi[k].correction;
    nd.L = gn.L;
    nd.R = gn.R;
    nd.vertex_count = res.reports[k].vertices;
    nd.margin = k < d.certificate.node_margin.size() && std::isfinite(d.certificate.node_margin[k])
                    ? d.certificate.node_margin[k]
                    : -1.0;
    art.nodes.push_back(std::move(nd));
  }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  lmi_scope.reset();

  // 6. Tube sets (SPEC §5), only for a certified design.
  if (run.compute_sets && problem.sets.compute && art.feasible) {
    res.sets_attempted = true;
    const auto sets_budget = phaseBudget(problem.sets.time_limit, "sets.time_limit", sets_limit_text);
    const core::Budget::Scope sets_scope(*sets_budget);
    log("design: tube sets of " + std::to_string(node_count) + " nodes (W, Z_x, tightening, X_f)");
    // Inputs as the tube-set module defines them from a problem and a solved design.
    const core::DiscreteModel plant = makePlantFor(problem);
    TubeSetInput in = tubeSetInputFor(problem, res.ldi, art.nodes);
    in.design_map = &dm;
    in.plant = &plant;
    GlpkLpSolver lp;
    try {
      sets_budget->check("the tube sets");  // nothing left after the LMI phase: stop before the sampling
      const auto ts = computeTubeSets(in, problem.sets, lp);
      applyTubeSets(ts, art);
      res.rpi_lower_bound = ts.rpi_lower_bound;
      res.rpi_box = ts.rpi_box;
      res.sets_status = toString(ts.status);
      res.sets_summary = summarizeTubeSets(ts, art.state_names);
      if (ts.status != TubeSetStatus::kCertified && problem.sets.rci_iterations > 0) {
        RciBoundOptions ro;
        ro.max_iterations = problem.sets.rci_iterations;
        res.rci_bound = rciBoundOfTubeSets(in, res.ldi, ts, ro);
        res.sets_summary += "  " + res.rci_bound.summary(art.state_names) + "\n";
      }
      art.certification = certificationReport(res, &ts);
    } catch (const core::BudgetExceeded&) {
      art.sets.computed = false;
      art.sets.certified = false;
      res.sets_status = "stopped by the time limit";
      art.sets.message = "stopped by the time limit";
      res.time_limit_stop = stopText(
          "the tube sets", sets_limit_text,
          "the LMI (9) on " + std::to_string(node_count) + " nodes (worst margin " + fmt(art.certificate.worst_margin) + ")",
          "the tube sets (RPI Z_x, tightening, X_f)",
          "raise --time-limit or sets.time_limit, or shrink bounds.disturbance or the model mismatch "
          "(bounds.state_error, fewer or narrower cells), or lower sets.max_iterations / sets.terminal_row_cap so that "
          "a hopeless computation ends with its own verdict");
      res.sets_summary = res.time_limit_stop + "\n";
      art.certification = certificationReport(res, nullptr);
    }
  } else {
    art.certification = certificationReport(res, nullptr);
  }
  return res;
}

std::string summarizeDesign(const DesignResult& r) {
  const auto& a = r.artifact;
  std::ostringstream s;
  s << std::left << std::setw(6) << "node" << std::setw(9) << "theta" << std::setw(14) << "successors"
    << std::setw(12) << "enclosure" << std::setw(10) << "vertices" << std::setw(16) << "samples out"
    << std::setw(12) << "margin" << std::setw(12) << "|K|" << "tr P\n";
  for (std::size_t k = 0; k < a.nodes.size(); ++k) {
    const auto& nd = a.nodes[k];
    std::string succ;
    for (int j : nd.successors) {
      if (!succ.empty()) succ += ',';
      succ += std::to_string(j);
    }
    const auto& rep = r.reports[k];
    s << std::left << std::setw(6) << nd.id << std::setw(9) << (nd.theta.size() ? fmt(nd.theta[0], 4) : "-")
      << std::setw(14) << succ << std::setw(12) << rep.enclosure << std::setw(10) << nd.vertex_count
      << std::setw(16) << (std::to_string(rep.samples.outside) + "/" + std::to_string(rep.samples.samples))
      << std::setw(12) << (nd.K.size() ? fmt(nd.margin) : "-") << std::setw(12)
      << (nd.K.size() ? fmt(nd.K.norm()) : "-") << (nd.P.size() ? fmt(nd.P.trace()) : "-") << "\n";
  }
  s << "SDP: " << r.size.lmi_blocks << " LMI blocks (" << r.size.blocks << " in all, dimension " << r.size.dimension
    << "), " << r.size.variables << " variables; " << a.solver.name << " " << a.solver.status << ", "
    << a.solver.iterations << " iterations, " << fmt(a.solver.seconds) << " s\n";
  if (a.feasible) {
    s << "certificate: holds, worst margin " << fmt(a.certificate.worst_margin, 4) << " at node "
      << a.certificate.node << " -> " << a.certificate.successor << ", vertex " << a.certificate.vertex << "\n";
  } else {
    s << "certificate: FAILS";
    if (a.certificate.node >= 0)
      s << " (worst margin " << fmt(a.certificate.worst_margin, 4) << " at node " << a.certificate.node << " -> "
        << a.certificate.successor << ", vertex " << a.certificate.vertex << ")";
    s << "\n";
    if (!a.infeasible_nodes.empty()) {
      s << "infeasible nodes:";
      for (int i : a.infeasible_nodes) s << " " << i;
      s << "\n";
    }
    if (!a.infeasible_edges.empty()) {
      s << "infeasible edges:";
      for (const auto& [i, j] : a.infeasible_edges) s << " " << i << "->" << j;
      s << "\n";
    }
    if (!a.diagnosis.empty()) s << a.diagnosis << "\n";
  }
  if (!r.tube_gains_summary.empty()) s << "tube-aware gains:\n" << r.tube_gains_summary;
  for (const auto& w : r.warnings) s << "warning: " << w << "\n";
  return s.str();
}

std::string summarizeCertification(const core::CertificationReport& c) {
  std::ostringstream s;
  s << "certification:\n";
  for (const auto& l : c.links)
    s << "  " << std::left << std::setw(58) << l.name << std::setw(14) << l.method << std::setw(6)
      << (l.holds ? "ok" : "FAILS") << "margin " << std::setw(11) << fmt(l.margin, 4) << l.detail << "\n";
  s << "certified: " << (c.certified ? "true" : "false");
  if (!c.certified) s << " (weakest link: " << c.weakest << ")";
  s << "\n";
  return s.str();
}

}  // namespace tubewalk::design
