#pragma once
/// @file commands.hpp
/// Subcommands of the `tubewalk` CLI. Each register function adds one subcommand to the app and
/// sets `exit_code` when it runs. Exit codes: 0 success, 2 bad input, 3 reported infeasibility or
/// unreachable goal, 1 internal error.
#include <CLI/CLI.hpp>

namespace tubewalk::apps {

inline constexpr int kExitOk = 0;
inline constexpr int kExitInternal = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitInfeasible = 3;

struct CommandContext {
  int exit_code = kExitOk;
};

/// `tubewalk graph PROBLEM.yaml [--dot FILE] [--json]` (apps/cmd_graph.cpp).
void registerGraphCommand(CLI::App& app, CommandContext& ctx);

/// `tubewalk sets DESIGN.json [--plot DIR]` (apps/cmd_sets.cpp).
void registerSetsCommand(CLI::App& app, CommandContext& ctx);

/// `tubewalk simulate PROBLEM.yaml --design DESIGN.json --reference REF.csv -o LOG.csv` (apps/cmd_simulate.cpp).
void registerSimulateCommand(CLI::App& app, CommandContext& ctx);

/// `tubewalk qp-dump PROBLEM.yaml --design DESIGN.json --reference REF.csv --step K -o QP.json` (apps/cmd_qpdump.cpp).
void registerQpDumpCommand(CLI::App& app, CommandContext& ctx);

/// `tubewalk plan MISSION.yaml [--design DESIGN.json] -o REF.csv [--plot FILE.png]` (apps/cmd_plan.cpp).
void registerPlanCommand(CLI::App& app, CommandContext& ctx);

/// `tubewalk mission MISSION.yaml --out DIR` (apps/cmd_mission.cpp).
void registerMissionCommand(CLI::App& app, CommandContext& ctx);

/// `tubewalk montecarlo MISSION.yaml --runs N --seed S --out DIR` (apps/cmd_mission.cpp).
void registerMonteCarloCommand(CLI::App& app, CommandContext& ctx);

/// `tubewalk design PROBLEM.yaml [--no-sets] [-o DESIGN.json]` (apps/cmd_design.cpp).
void registerDesignCommand(CLI::App& app, CommandContext& ctx);

/// `tubewalk export DESIGN.json [--reference REF.csv] --out DIR` (apps/cmd_export.cpp).
void registerExportCommand(CLI::App& app, CommandContext& ctx);

/// `tubewalk study STUDY.yaml --out DIR` (apps/cmd_study.cpp).
void registerStudyCommand(CLI::App& app, CommandContext& ctx);

/// `tubewalk check FILE... [--kind K] [--design DESIGN.json]` (apps/cmd_check.cpp).
void registerCheckCommand(CLI::App& app, CommandContext& ctx);

}  // namespace tubewalk::apps
