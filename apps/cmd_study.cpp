// `tubewalk study STUDY.yaml --out DIR`: grid sweeps of problem-file values with bisection for the
// largest certified scale of chosen bounds; writes DIR/study.csv, study.md, study.png.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "tubewalk/missions/mission_run.hpp"
#include "tubewalk/missions/progress.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/core/input_file.hpp"
#include "tubewalk/design/study.hpp"

namespace tubewalk::apps {
namespace {

struct StudyCliOptions {
  std::string study;
  std::string out;
  bool quiet = false;
  bool quick = false;
  bool no_sets = false;
};

void runStudyCommand(const StudyCliOptions& o, CommandContext& ctx) {
  // Regular file of bounded size, UTF-8, bounded nesting, before any YAML parser sees it (a
  // device such as /dev/zero would be read forever).
  core::checkYamlText(core::readInputFile(o.study, "study file"), o.study);
  if (missions::isHorizonStudy(o.study)) {
    ctx.exit_code = missions::runHorizonStudy(o.study, o.out, o.quiet, o.quick, std::cout, std::cerr, o.no_sets);
    return;
  }
  if (o.no_sets) throw InputError("--no-sets", o.study, "applies to horizon studies (type: horizon) only");
  design::StudySpec spec = design::loadStudy(o.study);
  if (o.quick) {  // ctest quick mode: the ends of every axis, a coarse bisection
    for (auto& a : spec.grid)
      if (a.values.size() > 2) a.values = {a.values.front(), a.values.back()};
    if (spec.has_bisection)
      spec.bisection.tolerance = std::max(spec.bisection.tolerance, (spec.bisection.upper - spec.bisection.lower) / 4.0);
    spec.sample_check = 0;
  }
  missions::ProgressBar bar(!o.quiet);
  const design::StudyResult r =
      design::runStudy(spec, [&bar](int done, int total, const std::string& label) { bar.update(done, total, label); });
  bar.finish();
  const auto warnings = design::writeStudyOutputs(r, o.out);
  int feasible = 0;
  for (const auto& p : r.points) feasible += p.feasible ? 1 : 0;
  std::cout << "study " << spec.title << ": " << r.points.size() << " points, " << feasible << " certified, "
            << r.seconds << " s\n";
  std::cout << "wrote " << o.out << "/study.csv, " << o.out << "/study.md";
  bool png = true;
  for (const auto& w : warnings) {
    if (w.find("study.png") != std::string::npos) png = false;
  }
  if (png) std::cout << ", " << o.out << "/study.png";
  std::cout << "\n";
  for (const auto& w : warnings) std::cerr << "warning: " << w << "\n";
  ctx.exit_code = kExitOk;
}

}  // namespace

void registerStudyCommand(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<StudyCliOptions>();
  CLI::App* cmd = app.add_subcommand("study", "Feasibility study (grid sweeps and bisection over problem-file values) or, with `type: horizon`, the closed-loop horizon study");
  cmd->add_option("STUDY", o->study, "study YAML file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "output directory (study.csv, study.md, study.png)")->required();
  cmd->add_flag("-q,--quiet", o->quiet, "no progress bar");
  cmd->add_flag("--quick", o->quick, "quick mode (ctest): the ends of every grid axis, a coarse bisection; "
                                     "horizon studies: first and last horizon, 2 flights each");
  cmd->add_flag("--no-sets", o->no_sets,
                "horizon studies: design without tube sets and fly with the untightened constraints (not certified; "
                "stated in the table header)");
  cmd->callback([o, &ctx] { runStudyCommand(*o, ctx); });
}

}  // namespace tubewalk::apps
