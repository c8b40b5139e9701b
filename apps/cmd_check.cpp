// `tubewalk check FILE... [--kind K] [--design DESIGN.json]`: loads each input file exactly as the
// commands that use it do and reports the first broken rule (exit 2) or "ok" (exit 0). Nothing
// is designed, planned or flown, so it is instantaneous: a first check for a new file, and the
// entry point of the mutation-fuzz campaign (scripts/fuzz-campaign.py).
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "tubewalk/core/design_artifact.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/core/input_file.hpp"
#include "tubewalk/core/reference.hpp"
#include "tubewalk/design/envelope_study.hpp"
#include "tubewalk/design/study.hpp"
#include "tubewalk/graph/problem.hpp"
#include "tubewalk/missions/mission_run.hpp"
#include "tubewalk/planning/mission.hpp"

namespace tubewalk::apps {
namespace {

struct CheckOptions {
  std::vector<std::string> files;
  std::string kind = "auto";
  std::string design;
};

/// Kind of a file from its extension and, for YAML, its top-level keys.
std::string detectKind(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".json") return "design";
  if (ext == ".csv") return "reference";
  const std::string text = core::readInputFile(path, "input file");
  core::checkYamlText(text, path);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError("(document)", "malformed YAML", e.msg, path, e.mark.line >= 0 ? e.mark.line + 1 : 0);
  }
  if (!root.IsMap()) return "problem";  // the problem loader says what is wrong
  for (const auto& kv : root) {
    if (!kv.first.IsScalar()) continue;
    const std::string& k = kv.first.Scalar();
    if (k == "type" || k == "grid" || k == "bisection" || k == "horizons") return "study";
    if (k == "goal" || k == "start" || k == "obstacles") return "mission";
  }
  return "problem";
}

void checkOne(const std::string& path, const CheckOptions& o) {
  const std::string kind = o.kind == "auto" ? detectKind(path) : o.kind;
  if (kind == "problem") {
    const graph::Problem p = graph::loadProblem(path);
    std::cout << path << ": ok: problem " << p.name << ", " << p.graph.size() << " nodes, " << p.graph.edgeCount()
              << " edges\n";
  } else if (kind == "mission") {
    const planning::Mission m = planning::loadMission(path);
    std::cout << path << ": ok: mission " << m.name << " on " << m.problem_file << "\n";
  } else if (kind == "study") {
    // The same dispatch as `tubewalk study` (apps/cmd_study.cpp): horizon, envelope, grid study.
    core::checkYamlText(core::readInputFile(path, "study file"), path);
    if (missions::isHorizonStudy(path)) {
      const std::string mission = missions::checkHorizonStudy(path);
      std::cout << path << ": ok: horizon study of " << mission << "\n";
    } else if (design::isEnvelopeStudy(path)) {
      const design::EnvelopeSpec e = design::loadEnvelopeStudy(path);
      std::cout << path << ": ok: envelope study on " << e.problem_file << "\n";
    } else {
      const design::StudySpec s = design::loadStudy(path);
      std::cout << path << ": ok: study " << s.title << ", " << s.grid.size() << " grid axes"
                << (s.has_bisection ? ", bisection" : "") << "\n";
    }
  } else if (kind == "design") {
    const core::DesignArtifact d = core::readDesignArtifact(path);
    std::cout << path << ": ok: design of " << d.model << ", " << d.nodes.size() << " nodes, "
              << (d.feasible ? "feasible" : "infeasible") << ", sets " << (d.sets.computed ? "computed" : "none")
              << "\n";
  } else if (kind == "reference") {
    std::vector<std::string> states, inputs;
    if (!o.design.empty()) {
      const core::DesignArtifact d = core::readDesignArtifact(o.design);
      states = d.state_names;
      inputs = d.input_names;
    }
    const core::Reference r = core::readReference(path, states, inputs);
    std::cout << path << ": ok: reference of " << r.size() << " samples\n";
  } else {
    throw InputError("--kind", kind, "must be auto, problem, mission, study, design or reference");
  }
}

}  // namespace

void registerCheckCommand(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<CheckOptions>();
  auto* cmd = app.add_subcommand("check", "Load and validate input files without running anything (exit 0 ok, 2 not)");
  cmd->add_option("FILE", o->files, "problem, mission, study (YAML), design (DESIGN.json) or reference (REF.csv)")
      ->required();
  cmd->add_option("--kind", o->kind, "auto (from extension and keys), problem, mission, study, design, reference");
  cmd->add_option("--design", o->design, "DESIGN.json whose state and input names a reference must use");
  cmd->callback([o, &ctx] {
    // One file: its error is the command's error (exit 2). Several: every file is checked, each
    // result is one stdout line `FILE: ok: ...` or `FILE: error: MESSAGE`, exit 2 if any failed.
    bool bad = false;
    for (const auto& f : o->files) {
      try {
        checkOne(f, *o);
      } catch (const InputError& e) {
        if (o->files.size() == 1) throw;
        std::cout << f << ": error: " << e.what() << std::endl;
        bad = true;
      }
    }
    ctx.exit_code = bad ? kExitBadInput : kExitOk;
  });
}

}  // namespace tubewalk::apps
