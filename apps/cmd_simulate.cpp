// `tubewalk simulate PROBLEM.yaml --design DESIGN.json --reference REF.csv -o LOG.csv`: the
// closed loop of the tube MPC on the RK4 plant. The problem file gives the plant (model and its
// parameters, D, U, ΔX for a design without sets); flags choose Coriolis, sub-steps, the
// disturbance mode and seed, the initial offset and the length.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "cli_parse.hpp"
#include "tubewalk/core/input_file.hpp"
#include "commands.hpp"
#include "tubewalk/core/design_artifact.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/core/model_registry.hpp"
#include "tubewalk/core/reference.hpp"
#include "tubewalk/graph/problem.hpp"
#include "tubewalk/planning/mission.hpp"
#include "tubewalk/planning/online_planner.hpp"
#include "tubewalk/planning/planner.hpp"
#include "tubewalk/runtime/simulator.hpp"

namespace tubewalk::apps {
namespace {

struct SimulateOptions {
  std::string problem, design, reference, output;
  PlantCliOptions plant;
  int steps = -1;
  int extra_samples = 0;
  std::string offset;
  int max_iterations = -1;
  bool no_warm_start = false;
  bool quiet = false;
  // Online replanning (issue 18, planning::OnlinePlanner): at replan_at the hover goal changes to
  // new_goal; the planner runs on its own thread beside the loop, which runs in wall time
  // (T_s × the mission's replan.time_scale, or --time-scale) and adopts the plan when it arrives.
  std::string mission;
  double replan_at = -1.0;
  std::string new_goal;
  double time_scale = -1.0;
  double replan_deadline = -1.0;
  double replan_latency = -1.0;
};

std::string fmt(double v, const char* f = "%.4g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

void runSimulate(const SimulateOptions& o, CommandContext& ctx) {
  const graph::Problem pr = graph::loadProblem(o.problem);
  const core::DesignArtifact design = core::readDesignArtifact(o.design);
  if (design.model != pr.model->name())
    throw InputError("model", design.model, "the design's model must be the problem's " + pr.model->name(), o.design);
  if (!design.problem_hash.empty() && design.problem_hash != pr.hash)
    std::cerr << "warning: " << o.design << " was designed for a different problem file (hash " << design.problem_hash
              << ", " << o.problem << " has " << pr.hash << ")\n";
  if (!design.feasible) std::cerr << "warning: " << o.design << " is not a feasible design; simulating anyway\n";
  const core::Reference ref = core::readReference(o.reference, design.state_names, design.input_names);
  warnReferenceInputs(pr, design, ref, o.reference, std::cerr);

  runtime::TubeMpcOptions mo;
  mo.input_limits = pr.bounds.input_limits;
  mo.state_error_bound = pr.bounds.state_error;
  mo.max_iterations = o.max_iterations;
  mo.warm_start = !o.no_warm_start;
  runtime::TubeMpc mpc(runtime::Scheduler(design, ref, o.reference), mo);
  if (mpc.untightened())
    std::cerr << "warning: the design has no tube sets: untightened constraints from " << o.problem
              << ", tube start x0 = measured error\n";

  // Plant: the problem's model with its parameters, Coriolis as asked.
  const std::map<std::string, double> params = plantParameters(pr, o.plant);
  runtime::Plant plant = makePlant(pr, o.plant, design.sample_time, mpc.inputLimits());

  runtime::SimulationOptions so;
  so.steps = o.steps;
  so.extra_samples = o.extra_samples;
  so.initial_offset = parseStateOffset(o.offset, pr.model->stateNames());
  runtime::SimulationLog log;
  bool replan_failed = false;
  if (o.replan_at < 0.0) {
    log = runtime::simulate(mpc, plant, so);
  } else {
    // Parse the new goal and the mission the replan needs.
    if (o.mission.empty()) throw InputError("--mission", "", "is required with --replan-at");
    double gx = 0.0, gz = 0.0;
    {
      // The number syntax of every reader (core::parseDecimal: no hex, inf or nan, no spaces).
      const auto comma = o.new_goal.find(',');
      const std::string rule = "must be X,Z (two finite decimal numbers, metres)";
      if (comma == std::string::npos) throw InputError("--new-goal", o.new_goal, rule);
      const std::string a = o.new_goal.substr(0, comma), b = o.new_goal.substr(comma + 1);
      if (core::parseDecimal(a, gx) || core::parseDecimal(b, gz) || !std::isfinite(gx) || !std::isfinite(gz))
        throw InputError("--new-goal", o.new_goal, rule);
    }
    const planning::Mission mission = planning::loadMission(o.mission);
    if (mission.problem.hash != pr.hash)
      throw InputError("--mission", o.mission, "flies " + mission.problem_file + ", not " + o.problem);
    planning::Mission online = mission;
    if (o.time_scale > 0.0) online.replan.time_scale = o.time_scale;
    core::ReferenceExchange ex(design.state_names.empty() ? pr.model->stateDim() : static_cast<int>(design.state_names.size()),
                               design.input_names.empty() ? pr.model->inputDim() : static_cast<int>(design.input_names.size()),
                               ref.size() + static_cast<int>(std::ceil((o.replan_at + 60.0 + mission.max_duration) /
                                                                       design.sample_time)));
    if (o.replan_deadline > 0.0) online.replan.deadline = o.replan_deadline;
    planning::OnlinePlannerOptions po = planning::onlinePlannerOptions(online);
    if (o.replan_latency > 0.0) po.first_latency = o.replan_latency;
    planning::OnlinePlanner planner(online, design, ref, ex, {{o.replan_at, gx, gz, 0}}, po);
    runtime::OnlineSimulationOptions oo;
    oo.base = so;
    oo.time_scale = online.replan.time_scale;
    runtime::OnlineLoopStats ls;
    planner.start();
    log = runtime::simulateOnline(mpc, plant, ex, oo, &ls);
    planner.join();
    const planning::ReplanRecord& r = planner.records().front();
    if (!r.adopted) {
      replan_failed = true;
      std::cerr << "replan at t = " << fmt(o.replan_at) << " s to (" << fmt(gx) << ", " << fmt(gz) << "): not adopted ("
                << r.attempts << " attempts, " << planning::toString(r.status)
                << (r.refusal != core::Refusal::kNone ? std::string(", refused: ") + core::toString(r.refusal) : std::string())
                << "): " << r.message << "; flew the current reference\n";
    } else if (!o.quiet) {
      std::cout << "replanned online to (" << fmt(gx) << ", " << fmt(gz) << ") at t = " << fmt(o.replan_at)
                << " s: adopted at sample " << r.answer_sample << ", spliced at sample " << r.splice_sample << " (t = "
                << fmt(static_cast<double>(r.splice_sample) * design.sample_time) << " s), " << r.attempts
                << " attempt(s), solve " << fmt(r.solve_seconds.empty() ? 0.0 : r.solve_seconds.back(), "%.2f")
                << " s wall; loop at T_s x " << fmt(oo.time_scale) << ": " << ls.missed_deadlines
                << " missed deadlines, max step " << fmt(1e3 * ls.max_step_seconds, "%.2f") << " ms\n";
    }
  }
  runtime::writeLog(log, o.output);

  const runtime::SimulationSummary s = runtime::summarize(log, mpc.scheduler().angleStates());
  if (!o.quiet) {
    std::cout << "simulated " << s.samples << " samples (" << fmt(s.samples * design.sample_time) << " s), plant "
              << pr.model->name() << " coriolis " << (params.count("coriolis") && params.at("coriolis") != 0.0 ? "on" : "off")
              << ", RK4 x" << o.plant.substeps << ", disturbance " << o.plant.disturbance << " (seed " << o.plant.seed
              << ")\n";
    std::cout << "steps: " << s.optimal << " optimal, " << s.suboptimal << " suboptimal, " << s.fallback << " fallback, "
              << s.invalid << " invalid measurement\n";
    std::cout << "QP iterations: mean " << fmt(s.mean_iterations, "%.2f") << ", max " << s.max_iterations
              << "; step time: mean " << fmt(1e6 * s.mean_solve_seconds, "%.1f") << " us, max "
              << fmt(1e6 * s.max_solve_seconds, "%.1f") << " us\n";
    const auto names = pr.model->stateNames();
    std::cout << "max |error|:";
    for (Index i = 0; i < s.max_abs_error.size(); ++i)
      std::cout << " " << names[static_cast<std::size_t>(i)] << " " << fmt(s.max_abs_error[i]);
    std::cout << "\nfinal |error|:";
    for (Index i = 0; i < s.final_error.size(); ++i)
      std::cout << " " << names[static_cast<std::size_t>(i)] << " " << fmt(std::abs(s.final_error[i]));
    const auto inames = pr.model->inputNames();
    std::cout << "\ninput range:";
    for (Index i = 0; i < s.u_min.size(); ++i)
      std::cout << " " << inames[static_cast<std::size_t>(i)] << " [" << fmt(s.u_min[i]) << ", " << fmt(s.u_max[i]) << "]";
    std::cout << "\nlog: " << o.output << "\n";
  }
  ctx.exit_code = replan_failed ? kExitInfeasible : kExitOk;
}

}  // namespace

void registerSimulateCommand(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<SimulateOptions>();
  CLI::App* c = app.add_subcommand("simulate", "closed-loop simulation of the tube MPC on the RK4 plant");
  c->add_option("problem", o->problem, "problem file (plant model, D, U)")->required()->check(CLI::ExistingFile);
  c->add_option("--design", o->design, "design artifact (DESIGN.json)")->required()->check(CLI::ExistingFile);
  c->add_option("--reference", o->reference, "reference with its walk (REF.csv)")->required()->check(CLI::ExistingFile);
  c->add_option("-o,--output", o->output, "log file (CSV, one row per sample)")->required();
  // A tube MPC is there to reject disturbances: simulate flies with them unless told otherwise
  // (uniform in the problem's D, seed 1; `--disturbance none` for the nominal loop).
  o->plant.disturbance = "uniform";
  addPlantOptions(c, o->plant);
  c->add_option("--steps", o->steps, "samples to simulate (default: reference length + --extra-samples)")
      ->check(CLI::Range(0, 100000000));
  c->add_option("--extra-samples", o->extra_samples, "samples after the reference end (reference held)")
      ->check(CLI::Range(0, 100000000));
  c->add_option("--offset", o->offset, "initial state offset from x_ref(0), e.g. z=0.2,x=0.1");
  c->add_option("--max-iterations", o->max_iterations, "QP iteration budget (default: the design's)")
      ->check(CLI::Range(1, 100000));
  c->add_flag("--no-warm-start", o->no_warm_start, "start every QP cold");
  c->add_option("--mission", o->mission, "mission file, needed by --replan-at (planner settings, obstacles)")
      ->check(CLI::ExistingFile);
  c->add_option("--replan-at", o->replan_at, "online replanning: the hover goal changes at T (s); the plan is made "
                                             "beside the loop (in wall time) and spliced in when it arrives")
      ->check(CLI::Range(0.0, 1e9));
  c->add_option("--time-scale", o->time_scale, "with --replan-at: wall s per simulated s of the loop "
                                               "(default: the mission's replan.time_scale)")
      ->check(CLI::Range(1e-3, 100.0));
  c->add_option("--replan-deadline", o->replan_deadline, "with --replan-at: wall-time deadline of the solve (s; default: "
                                                         "the mission's replan.deadline)")
      ->check(CLI::Range(1e-3, 1e6));
  c->add_option("--replan-latency", o->replan_latency, "with --replan-at: latency (wall s) the first splice sample is "
                                                       "planned for (default: deadline + latency_margin)")
      ->check(CLI::Range(1e-3, 1e6));
  c->add_option("--new-goal", o->new_goal, "hover goal X,Z (m) of the replan");
  c->add_flag("-q,--quiet", o->quiet, "no summary on stdout");
  c->callback([o, &ctx] { runSimulate(*o, ctx); });
}

}  // namespace tubewalk::apps
