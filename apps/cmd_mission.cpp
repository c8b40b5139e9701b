// `tubewalk mission MISSION.yaml --out DIR` and `tubewalk montecarlo MISSION.yaml --runs N --seed S --out DIR`.
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "tubewalk/missions/mission_run.hpp"

namespace tubewalk::apps {

void registerMissionCommand(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<missions::MissionCommandOptions>();
  CLI::App* c = app.add_subcommand(
      "mission",
      "Design (or reuse a DESIGN.json with a matching problem hash), plan, fly with disturbances and report: writes "
      "DIR/design.json, reference.csv, log.csv, report.md, summary.json and trajectory/states/inputs/tube plots");
  c->add_option("mission", o->mission_path, "mission file (docs/mission-format.md)")->required();
  c->add_option("--out", o->out_dir, "output directory (created)")->required();
  c->add_option("--design", o->design_path, "reuse this DESIGN.json (its problem hash must match)");
  c->add_option("--extra-samples", o->extra_samples, "samples flown after the end of the reference")
      ->check(CLI::Range(0, 100000));
  c->add_option("--seed", o->seed, "disturbance seed (default: the mission's)");
  c->add_flag("--no-plots", [o](std::int64_t) { o->plots = false; }, "skip the PNG plots");
  c->add_flag("--quiet", o->quiet, "print nothing but errors");
  c->add_flag("--no-sets", o->no_sets,
              "design without tube sets and fly with the untightened constraints (reported as not certified)");
  c->callback([o, &ctx] { ctx.exit_code = missions::runMissionCommand(*o, std::cout, std::cerr); });
}

void registerMonteCarloCommand(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<missions::MonteCarloOptions>();
  CLI::App* c = app.add_subcommand(
      "montecarlo",
      "N closed-loop flights of a mission with random admissible initial errors and random disturbances in D "
      "(uniform and vertex-switching), in parallel; writes DIR/montecarlo.{csv,md,json,png}");
  c->add_option("mission", o->mission_path, "mission file")->required();
  c->add_option("--runs", o->runs, "number of flights")->check(CLI::Range(1, 1000000));
  c->add_option("--seed", o->seed, "base seed");
  c->add_option("--out", o->out_dir, "output directory (created)")->required();
  c->add_option("--design", o->design_path, "reuse this DESIGN.json (its problem hash must match)");
  c->add_option("--threads", o->threads, "worker threads (0: all cores)")->check(CLI::Range(0, 256));
  c->add_option("--extra-samples", o->extra_samples, "samples flown after the end of the reference")
      ->check(CLI::Range(0, 100000));
  c->add_flag("--no-plots", [o](std::int64_t) { o->plots = false; }, "skip the PNG plot");
  c->add_flag("--quiet", o->quiet, "no progress display");
  c->add_flag("--no-sets", o->no_sets,
              "design without tube sets and fly with the untightened constraints (reported as not certified)");
  c->callback([o, &ctx] { ctx.exit_code = missions::runMonteCarloCommand(*o, std::cout, std::cerr); });
}

}  // namespace tubewalk::apps
