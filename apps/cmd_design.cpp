// `tubewalk design PROBLEM.yaml [--no-sets] [-o DESIGN.json]`: Jacobian polytopes, LMI (9) on
// CSDP, the double-precision certificate, the infeasibility diagnosis and the tube sets.
// Exit 0: certified design (LMI certificate and, when computed, the tube sets); 3: infeasible or
// not certified (reported, the artifact is still written); 2: bad input.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "tubewalk/core/budget.hpp"
#include "tubewalk/core/design_artifact.hpp"
#include "tubewalk/design/design.hpp"
#include "tubewalk/graph/problem.hpp"

namespace tubewalk::apps {
namespace {

struct DesignCliOptions {
  std::string problem;
  std::string output;
  bool no_sets = false;
  bool common_q = false;
  bool no_diagnose = false;
  int samples = -1;
  bool verbose = false;
  bool quiet = false;
  double time_limit = 0.0;
  std::string terminal;  ///< overrides sets.terminal when set (decision 160)
};

void runDesign(const DesignCliOptions& o, CommandContext& ctx) {
  graph::Problem problem = graph::loadProblem(o.problem);
  if (!o.terminal.empty()) problem.sets.terminal = o.terminal;
  // Progress lines on stderr ("[design 12.3 s] ...", like `mission`) and the --time-limit budget.
  const auto t_start = std::chrono::steady_clock::now();
  core::Budget budget(o.time_limit, [&o, t_start](const std::string& line) {
    if (o.quiet) return;
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    char stamp[32];
    std::snprintf(stamp, sizeof stamp, "[design %6.1f s] ", t);
    std::cerr << stamp << line << "\n";
  });
  const core::Budget::Scope scope(budget);
  design::DesignRunOptions run;
  run.compute_sets = !o.no_sets;
  if (o.common_q) run.common_q = true;
  if (o.no_diagnose) run.diagnose = false;
  if (o.samples >= 0) run.sample_check = o.samples;
  (void)o.verbose;  // progress lines are on by default now (-q silences them)
  design::DesignResult r;
  try {
    r = design::designProblem(problem, run);
  } catch (const core::BudgetExceeded& e) {  // before the LMI: nothing to report but the reason
    std::cout << "NOT certified: " << e.what() << " (Jacobian polytopes); raise --time-limit or design.time_limit\n";
    ctx.exit_code = kExitInfeasible;
    return;
  }
  const double whole = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  std::cout << "design of " << problem.file << " (" << problem.name << "): " << r.artifact.nodes.size()
            << " nodes, " << problem.graph.edgeCount() << " edges, " << r.artifact.discretization << "/"
            << r.artifact.substeps << ", T_s = " << r.artifact.sample_time << " s\n";
  std::cout << design::summarizeDesign(r);
  if (r.sets_attempted) {
    std::cout << "tube sets: " << r.sets_status << "\n" << r.sets_summary;
    if (!r.sets_summary.empty() && r.sets_summary.back() != '\n') std::cout << "\n";
  } else if (!o.no_sets && problem.sets.compute && !r.certified()) {
    std::cout << "tube sets: skipped (design not certified)\n";
  }
  std::cout << "objective at the returned point " << r.artifact.objective << " (solver c'y " << r.artifact.objective_solver
            << ", dual bound " << r.artifact.objective_dual_bound << "); smallest LMI block eigenvalue at the point "
            << r.artifact.lmi_min_block_eigenvalue << " (>= 0: epsilon-feasible)\n";
  std::cout << design::summarizeCertification(r.artifact.certification);
  if (!o.output.empty()) {
    core::writeDesignArtifact(r.artifact, o.output);
    std::cout << "wrote " << o.output << "\n";
  }
  const bool sets_ok = !r.sets_attempted || r.artifact.sets.certified;
  if (!r.certified())
    std::cout << "NOT certified: infeasible";
  else if (!sets_ok)
    std::cout << "LMI certified, tube sets NOT certified (" << r.sets_status << ")";
  else
    std::cout << (r.sets_attempted ? "LMI and tube sets proved" : "LMI certified; no tube sets");
  std::cout << "; certified: " << (r.artifact.certified() ? "true" : "false");
  if (!r.artifact.certified()) std::cout << " (weakest link: " << r.artifact.certification.weakest << ")";
  // r.seconds is the LMI phase (polytopes, SDP, certificate, diagnosis); `whole` adds the tube sets.
  std::cout << " (LMI " << r.seconds << " s, whole design " << whole << " s)\n";
  if (!r.time_limit_stop.empty()) std::cout << "stopped: " << r.time_limit_stop << "\n";
  ctx.exit_code = r.certified() && sets_ok && r.time_limit_stop.empty() ? kExitOk : kExitInfeasible;
}

}  // namespace

void registerDesignCommand(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<DesignCliOptions>();
  CLI::App* cmd = app.add_subcommand("design", "Design gains K_i, terminal penalties P_i (LMI 9) and tube sets");
  cmd->add_option("PROBLEM", o->problem, "problem YAML file")->required()->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", o->output, "write the design artifact (DESIGN.json) here");
  cmd->add_flag("--no-sets", o->no_sets, "skip the tube sets (Z_x, tightening, X_f)");
  cmd->add_flag("--common-q", o->common_q, "one Q for all nodes (common Lyapunov function)");
  cmd->add_flag("--no-diagnose", o->no_diagnose, "do not search for infeasible nodes and edges");
  cmd->add_option("--samples", o->samples, "Jacobian samples per node for the polytope check (default: problem)")
      ->check(CLI::Range(0, 100000000));
  cmd->add_flag("-v,--verbose", o->verbose, "progress lines on stderr (the default; kept for compatibility)");
  cmd->add_flag("-q,--quiet", o->quiet, "no progress lines on stderr");
  cmd->add_option("--time-limit", o->time_limit,
                  "wall-clock limit in s for the whole design (0: none; the problem's design.time_limit and "
                  "sets.time_limit limit the phases); when it runs out: exit 3 with what was certified and what not")
      ->check(CLI::Range(0.0, 1e7));
  cmd->add_option("--terminal", o->terminal,
                  "terminal sets, overrides sets.terminal: maximal (maximal admissible sets, alpha_i Z_x when they "
                  "fail) or scaled_tube (X_f(i) = alpha_i Z_x directly)")
      ->check(CLI::IsMember({"maximal", "scaled_tube"}));
  cmd->callback([o, &ctx] { runDesign(*o, ctx); });
}

}  // namespace tubewalk::apps
