// `tubewalk qp-dump PROBLEM.yaml --design DESIGN.json --reference REF.csv --step K -o QP.json`:
// flies the closed loop of `tubewalk simulate` (same inputs and flags) up to sample K, then writes
// the QP of step K in the sparse form of docs/qp-format.md, the stage data it came from, and the
// solver's solution, status and iterations, for inspection and for comparison with other solvers.
// `tubewalk qp-dump MISSION.yaml [--design DESIGN.json] [--no-sets] --step K -o QP.json` prepares
// the mission as `tubewalk mission` does (design or reuse, plan) and dumps step K of its flight.
#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_parse.hpp"
#include "commands.hpp"
#include "tubewalk/missions/mission_run.hpp"
#include "tubewalk/core/design_artifact.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/core/model_registry.hpp"
#include "tubewalk/core/reference.hpp"
#include "tubewalk/graph/problem.hpp"
#include "tubewalk/runtime/qp.hpp"
#include "tubewalk/runtime/simulator.hpp"

namespace tubewalk::apps {
namespace {

using nlohmann::json;

struct QpDumpOptions {
  std::string problem, design, reference, output;
  long step = 0;
  PlantCliOptions plant;
  std::string offset;
  int max_iterations = -1;
  bool no_warm_start = false;
  bool no_sets = false;
  bool quiet = false;
};

/// A mission file names its problem file at the top level (docs/mission-format.md).
bool isMissionFile(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("problem:", 0) == 0) return true;
  return false;
}

/// A finite number, or null for ±infinity (JSON has no infinity; docs/qp-format.md).
json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

template <class V>
json vec(const V& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(num(static_cast<double>(v(i))));
  return a;
}
template <class M>
json mat(const M& m) {
  json a = json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    json row = json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(static_cast<double>(m(r, c)));
    a.push_back(row);
  }
  return a;
}
json dvec(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(num(x));
  return a;
}
json triplets(const std::vector<runtime::Triplet>& t, int rows, int cols) {
  json a = json::array();
  for (const auto& e : t) a.push_back(json::array({e.row, e.col, e.value}));
  return json{{"rows", rows}, {"cols", cols}, {"triplets", a}};
}

/// Variable names of z: x_i[state], u_i[input], t[state] (docs/qp-format.md).
json variableNames(const runtime::SparseQp& s, const core::DesignArtifact& d) {
  json names = json::array();
  for (int i = 0; i <= s.horizon; ++i)
    for (int k = 0; k < s.n; ++k) names.push_back("x_" + std::to_string(i) + "[" + d.state_names[static_cast<std::size_t>(k)] + "]");
  for (int i = 0; i < s.horizon; ++i)
    for (int k = 0; k < s.m; ++k) names.push_back("u_" + std::to_string(i) + "[" + d.input_names[static_cast<std::size_t>(k)] + "]");
  for (int k = s.tOffset(); k < s.n_vars; ++k)
    names.push_back("t[" + d.state_names[static_cast<std::size_t>(k - s.tOffset())] + "]");
  return names;
}

json stageData(const runtime::TubeMpc::Qp& qp) {
  const int N = qp.dims.horizon;
  json st;
  st["n"] = qp.dims.nx;
  st["m"] = qp.dims.nu;
  st["horizon"] = N;
  for (const char* key : {"A", "B", "c", "L", "R", "q", "r", "xlo", "xhi", "ulo", "uhi"}) st[key] = json::array();
  for (int i = 0; i < N; ++i) {
    st["A"].push_back(mat(qp.A[i]));
    st["B"].push_back(mat(qp.B[i]));
    st["c"].push_back(vec(qp.c[i]));
    st["L"].push_back(mat(qp.L[i]));
    st["R"].push_back(mat(qp.R[i]));
    st["q"].push_back(vec(qp.q[i]));
    st["r"].push_back(vec(qp.r[i]));
    st["ulo"].push_back(vec(qp.ulo[i]));
    st["uhi"].push_back(vec(qp.uhi[i]));
  }
  for (int i = 0; i <= N; ++i) {
    st["xlo"].push_back(vec(qp.xlo[i]));
    st["xhi"].push_back(vec(qp.xhi[i]));
  }
  st["P"] = mat(qp.P);
  st["p"] = vec(qp.p);
  const bool fixed = qp.start == runtime::StartKind::kFixed;
  st["start"] = fixed ? "fixed" : "polytope";
  if (fixed) {
    st["x0_fixed"] = vec(qp.x0_fixed);
  } else {
    st["H0"] = mat(qp.H0.topRows(qp.n_start));
    st["h0"] = vec(qp.h0.head(qp.n_start));
    st["e0"] = vec(qp.e0);
  }
  switch (qp.terminal) {
    case runtime::TerminalKind::kNone: st["terminal"] = "none"; break;
    case runtime::TerminalKind::kPolytope:
      st["terminal"] = "polytope";
      st["Hf"] = mat(qp.Hf.topRows(qp.n_terminal));
      st["hf"] = vec(qp.hf.head(qp.n_terminal));
      break;
    case runtime::TerminalKind::kSoftEquality:
      st["terminal"] = "soft_equality";
      st["zl"] = vec(qp.zl);
      st["zq"] = vec(qp.zq);
      break;
  }
  return st;
}

void runQpDump(const QpDumpOptions& o, CommandContext& ctx) {
  // Problem, design, reference and the stage-weight schedule: from the files, or from the mission.
  std::optional<missions::PreparedMission> prepared;
  std::optional<graph::Problem> problem;
  core::DesignArtifact design;
  core::Reference ref;
  std::string ref_source = o.reference;
  if (isMissionFile(o.problem)) {
    missions::PrepareOptions po;
    po.mission_path = o.problem;
    po.design_path = o.design;
    po.write_outputs = false;
    po.no_sets = o.no_sets;
    prepared.emplace();
    std::string why;
    const int rc = missions::prepareMission(po, *prepared, &why);
    if (rc != kExitOk) {
      std::cerr << "qp-dump " << o.problem << ": " << why << "\n";
      ctx.exit_code = rc;
      return;
    }
    design = prepared->design;
    ref = prepared->reference;
    ref_source = "planned reference";
  } else {
    if (o.design.empty()) throw InputError("--design", "", "is required with a problem file");
    if (o.reference.empty()) throw InputError("--reference", "", "is required with a problem file");
    problem.emplace(graph::loadProblem(o.problem));
    design = core::readDesignArtifact(o.design);
    if (design.model != problem->model->name())
      throw InputError("model", design.model, "the design's model must be the problem's " + problem->model->name(),
                       o.design);
    if (!design.problem_hash.empty() && design.problem_hash != problem->hash)
      std::cerr << "warning: " << o.design << " was designed for a different problem file\n";
    ref = core::readReference(o.reference, design.state_names, design.input_names);
    warnReferenceInputs(*problem, design, ref, o.reference, std::cerr);
  }
  const graph::Problem& pr = prepared ? prepared->mission.problem : *problem;

  runtime::TubeMpcOptions mo;
  mo.input_limits = pr.bounds.input_limits;
  mo.state_error_bound = pr.bounds.state_error;
  mo.max_iterations = o.max_iterations;
  mo.warm_start = !o.no_warm_start;
  runtime::TubeMpc mpc(
      runtime::Scheduler(design, ref, ref_source, prepared ? missions::weightSchedule(prepared->mission) : runtime::WeightSchedule{}),
      mo);

  runtime::Plant plant = makePlant(pr, o.plant, design.sample_time, mpc.inputLimits());

  // The closed loop of `tubewalk simulate` over samples 0..K−1, then step K on the same
  // controller (so the warm start is the one the simulation would use).
  runtime::SimulationOptions so;
  so.steps = static_cast<int>(o.step);
  so.initial_offset = parseStateOffset(o.offset, pr.model->stateNames());
  const runtime::SimulationLog log = runtime::simulate(mpc, plant, so);
  const VectorXd x = log.final_state;
  VectorXd u(mpc.scheduler().inputDim());
  const runtime::StepResult r = mpc.step(o.step, x, u);
  if (r.status == runtime::StepStatus::kInvalidMeasurement)
    throw InputError("--step", std::to_string(o.step), "the simulated state at this sample is not finite");

  const runtime::TubeMpc::Qp& qp = mpc.qp();
  const runtime::SparseQp s = runtime::toSparse(qp);
  const runtime::QpInfo& info = mpc.solver().info();
  json j;
  j["format"] = "tubewalk-qp";
  j["version"] = 1;
  j["source"] = {{"problem", o.problem},
                 {"design", o.design},
                 {"reference", ref_source},
                 {"step", o.step},
                 {"t", mpc.scheduler().time(o.step)},
                 {"node", r.node},
                 {"state", vec(x)},
                 {"error", vec(mpc.error())},
                 {"untightened", r.untightened},
                 {"no_terminal_set", r.no_terminal_set}};
  j["stage"] = stageData(qp);
  j["qp"] = {{"objective", "0.5 z'Hz + g'z"},
             {"n_vars", s.n_vars},
             {"variables", variableNames(s, design)},
             {"H", triplets(s.H, s.n_vars, s.n_vars)},
             {"g", dvec(s.g)},
             {"lb", dvec(s.lb)},
             {"ub", dvec(s.ub)},
             {"n_eq", s.n_eq},
             {"A_eq", triplets(s.A_eq, s.n_eq, s.n_vars)},
             {"b_eq", dvec(s.b_eq)},
             {"n_ineq", s.n_ineq},
             {"G", triplets(s.G, s.n_ineq, s.n_vars)},
             {"h", dvec(s.h)}};
  json sol = {{"status", runtime::toString(info.status)},
              {"usable", runtime::isUsable(info.status)},
              {"iterations", info.iterations},
              {"screened", info.screened},
              {"polished", info.polished},
              {"tolerance", mpc.solver().settings().tolerance},
              {"step_status", runtime::toString(r.status)},
              {"u_applied", vec(u)}};
  if (runtime::isUsable(info.status)) {
    const runtime::SparsePoint p = runtime::toSparsePoint(qp, mpc.solution());
    sol["objective"] = info.objective;
    sol["stationarity"] = info.stationarity;
    sol["primal"] = info.primal;
    sol["complementarity"] = info.complementarity;
    sol["z"] = dvec(p.z);
    sol["y"] = dvec(p.y);
    sol["mu"] = dvec(p.mu);
    sol["lam_lo"] = dvec(p.lam_lo);
    sol["lam_hi"] = dvec(p.lam_hi);
  }
  j["solution"] = sol;

  std::ofstream out(o.output);
  if (!out) throw InputError("-o", o.output, "cannot be written");
  out << j.dump() << '\n';
  if (!out) throw InputError("-o", o.output, "cannot be written");
  if (!o.quiet)
    std::cout << "step " << o.step << " (node " << r.node << "): " << s.n_vars << " variables, " << s.n_eq
              << " equality rows, " << s.n_ineq << " inequality rows; QP " << runtime::toString(info.status) << " in "
              << info.iterations << " iterations\nwrote " << o.output << "\n";
  ctx.exit_code = kExitOk;
}

}  // namespace

void registerQpDumpCommand(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<QpDumpOptions>();
  CLI::App* c = app.add_subcommand("qp-dump", "write the QP of one closed-loop step (docs/qp-format.md)");
  c->add_option("problem", o->problem, "problem file (plant model, D, U), or a mission file (designed and planned)")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option("--design", o->design, "design artifact (DESIGN.json); required with a problem file, reused with a "
                                       "mission when its hash matches")
      ->check(CLI::ExistingFile);
  c->add_option("--reference", o->reference, "reference with its walk (REF.csv); required with a problem file")
      ->check(CLI::ExistingFile);
  c->add_flag("--no-sets", o->no_sets, "mission only: design without tube sets (untightened constraints)");
  c->add_option("--step", o->step, "sample K whose QP is written (the loop is simulated up to it)")
      ->required()
      ->check(CLI::Range(0L, 100000000L));
  c->add_option("-o,--output", o->output, "QP file (JSON)")->required();
  addPlantOptions(c, o->plant);
  c->add_option("--offset", o->offset, "initial state offset from x_ref(0), e.g. z=0.2,x=0.1");
  c->add_option("--max-iterations", o->max_iterations, "QP iteration budget (default: the design's)")
      ->check(CLI::Range(1, 100000));
  c->add_flag("--no-warm-start", o->no_warm_start, "start every QP cold");
  c->add_flag("-q,--quiet", o->quiet, "no summary on stdout");
  c->callback([o, &ctx] { runQpDump(*o, ctx); });
}

}  // namespace tubewalk::apps
