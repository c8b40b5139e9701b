// `tubewalk plan MISSION.yaml [--design DESIGN.json] -o REF.csv [--plot FILE.png]`: plans a
// mission (OMPL + Ipopt), checks the reference and its walk, writes REF.csv.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "tubewalk/core/budget.hpp"
#include "tubewalk/core/design_artifact.hpp"
#include "tubewalk/core/reference.hpp"
#include "tubewalk/planning/mission.hpp"
#include "tubewalk/planning/planner.hpp"

namespace tubewalk::apps {

void registerPlanCommand(CLI::App& app, CommandContext& ctx) {
  struct Args {
    std::string mission, design, output, plot, log;
    bool quiet = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("plan", "plan a mission: OMPL kinodynamic path, Ipopt refinement at T_s, REF.csv");
  cmd->add_option("mission", args->mission, "mission YAML (docs/mission-format.md)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--design", args->design, "DESIGN.json: plan on its certified nodes")->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", args->output, "reference CSV to write (REF.csv)")->required();
  cmd->add_option("--plot", args->plot, "PNG plot of the plan (gnuplot)");
  cmd->add_option("--log", args->log, "write the captured OMPL and Ipopt output to this file");
  cmd->add_flag("-q,--quiet", args->quiet, "print only failures");
  cmd->callback([args, &ctx] {
    const planning::Mission mission = planning::loadMission(args->mission);
    std::optional<core::DesignArtifact> design;
    if (!args->design.empty()) design = core::readDesignArtifact(args->design);
    // Progress lines on stderr ("[plan   1.2 s] plan: OMPL iteration ...", like `mission`).
    const auto t_start = std::chrono::steady_clock::now();
    const core::Budget budget(0.0, [quiet = args->quiet, t_start](const std::string& line) {
      if (quiet) return;
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
      char stamp[32];
      std::snprintf(stamp, sizeof stamp, "[plan %6.1f s] ", t);
      std::cerr << stamp << line << "\n";
    });
    const core::Budget::Scope scope(budget);
    const planning::PlanResult r = planning::planMission(mission, design ? &*design : nullptr);
    if (!args->log.empty()) {
      std::ofstream lf(args->log);
      if (r.kino) lf << r.kino->log;
      lf << r.ocp.log;
    }
    std::string cells;
    for (int c : r.certified) cells += (cells.empty() ? "" : " ") + std::to_string(c);
    if (r.status != planning::PlanStatus::kOk) {
      std::cerr << "plan: " << planning::toString(r.status) << ": " << r.message << "\n";
      ctx.exit_code = kExitInfeasible;
      return;
    }
    core::writeReference(r.reference, args->output);
    if (!args->quiet) {
      std::cout << std::setprecision(4) << "plan: ok, " << r.reference.size() << " samples, "
                << r.reference.t.back() << " s on cells {" << cells << "}\n"
                << "  " << r.message << "\n"
                << "  planner " << r.plan_seconds << " s, refinement " << r.refine_seconds << " s ("
                << r.ocp.iterations << " Ipopt iterations)\n"
                << "  max dynamics residual (RK4 at T_s) " << r.check.max_dynamics_residual << "\n";
      if (r.check.min_obstacle_clearance == std::numeric_limits<double>::infinity())
        std::cout << "  no obstacles\n";
      else
        std::cout << "  min clearance beyond the " << mission.obstacle_margin << " m margin: " << std::scientific
                  << r.check.min_obstacle_clearance << std::defaultfloat << " m (check tolerance -1e-7)\n";
      std::cout << "  wrote " << args->output << "\n";
    }
    if (!args->plot.empty()) {
      std::string why;
      if (!planning::writePlanPlot(mission, r.reference, args->plot, &why)) {
        std::cerr << "plan: plot not written: " << why << "\n";
        ctx.exit_code = kExitInternal;
        return;
      }
      if (!args->quiet) std::cout << "  wrote " << args->plot << "\n";
    }
    ctx.exit_code = kExitOk;
  });
}

}  // namespace tubewalk::apps
