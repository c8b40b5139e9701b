// `tubewalk study STUDY.yaml --out DIR`: grid sweeps of problem-file values with bisection for the
// largest certified scale of chosen bounds; writes DIR/study.csv, study.md, study.png.
// `--shard i/n` runs a deterministic 1/n of the points (DIR/study_shard.json only),
// `tubewalk study-merge DIR... --out OUT` joins the shards into the same outputs as one run, and
// `--slurm N` submits the shards as a Slurm job array plus a dependent merge job (docs/cluster.md).
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "tubewalk/missions/mission_run.hpp"
#include "tubewalk/missions/progress.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/core/input_file.hpp"
#include "tubewalk/core/budget.hpp"
#include "tubewalk/design/envelope_study.hpp"
#include "tubewalk/core/output_dir.hpp"
#include "tubewalk/design/study.hpp"

namespace tubewalk::apps {
namespace {

namespace fs = std::filesystem;

struct StudyCliOptions {
  std::string study;
  std::string out;
  bool quiet = false;
  bool quick = false;
  bool no_sets = false;
  std::string shard;                    ///< "i/n"
  int slurm = 0;                        ///< shards of a Slurm job array (0: run here)
  std::vector<std::string> sbatch_args; ///< extra #SBATCH lines (e.g. --partition=short)
  bool slurm_wait = false;              ///< wait for the merge job (sbatch --wait)
  std::string sbatch = "sbatch";        ///< the sbatch program
  double time_limit = 0.0;              ///< envelope studies: whole-study budget, s (0: none)
};

/// Single-quoted for a POSIX shell.
std::string shellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// Runs a command, returns its exit status and its standard output.
int runCapture(const std::string& cmd, std::string& out) {
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return -1;
  std::array<char, 256> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), p) != nullptr) out += buf.data();
  const int rc = pclose(p);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

void writeScript(const fs::path& file, const std::string& text) {
  std::ofstream f(file);
  if (!f) throw InputError("--out", file.string(), "cannot write the Slurm script");
  f << text;
  f.close();
  fs::permissions(file, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec, fs::perm_options::replace);
}

/// `--slurm N`: DIR/slurm/shards.sbatch (array 0..N-1, one shard each into DIR/shards/shard-i)
/// and DIR/slurm/merge.sbatch (afterok on the array; study-merge into DIR), submitted with sbatch.
int submitSlurm(const StudyCliOptions& o) {
  const fs::path out = fs::absolute(o.out);
  const fs::path sdir = out / "slurm";
  fs::create_directories(sdir);
  const std::string exe = fs::read_symlink("/proc/self/exe").string();
  // The tasks run in the submitting directory (--chdir) with the study path as given, so that the
  // paths the outputs print are those of an unsharded run from here.
  const std::string study = o.study;
  const std::string cwd = fs::current_path().string();
  const int n = o.slurm;
  std::string common;
  common += "#SBATCH --chdir=" + cwd + "\n";
  for (const auto& a : o.sbatch_args) common += "#SBATCH " + a + "\n";
  std::string array = "#!/bin/bash\n# tubewalk study shards as a Slurm job array (written by `tubewalk study --slurm`).\n";
  array += "#SBATCH --job-name=tubewalk-study\n#SBATCH --array=0-" + std::to_string(n - 1) + "\n";
  array += "#SBATCH --ntasks=1\n#SBATCH --output=" + (sdir / "shard-%a.log").string() + "\n" + common;
  array += "set -eu\nexec " + shellQuote(exe) + " study " + shellQuote(study) + " --out " +
           shellQuote((out / "shards").string()) + "/shard-\"$SLURM_ARRAY_TASK_ID\" --shard \"$SLURM_ARRAY_TASK_ID/" +
           std::to_string(n) + "\" --quiet" + (o.quick ? " --quick" : "") + "\n";
  std::string merge = "#!/bin/bash\n# Joins the shards of the array job (written by `tubewalk study --slurm`).\n";
  merge += "#SBATCH --job-name=tubewalk-study-merge\n#SBATCH --ntasks=1\n#SBATCH --output=" +
           (sdir / "merge.log").string() + "\n" + common + "set -eu\nexec " + shellQuote(exe) + " study-merge";
  for (int i = 0; i < n; ++i) merge += " " + shellQuote((out / "shards" / ("shard-" + std::to_string(i))).string());
  merge += " --out " + shellQuote(out.string()) + "\n";
  writeScript(sdir / "shards.sbatch", array);
  writeScript(sdir / "merge.sbatch", merge);
  std::string id;
  int rc = runCapture(shellQuote(o.sbatch) + " --parsable " + shellQuote((sdir / "shards.sbatch").string()), id);
  while (!id.empty() && (id.back() == '\n' || id.back() == ' ')) id.pop_back();
  if (const auto semi = id.find(';'); semi != std::string::npos) id.resize(semi);  // "id;cluster"
  if (rc != 0 || id.empty()) {
    std::cerr << "study: sbatch failed (exit " << rc << ") for " << (sdir / "shards.sbatch").string() << "\n";
    return kExitInternal;
  }
  std::cout << "submitted array job " << id << " (" << n << " shards): " << (sdir / "shards.sbatch").string() << "\n";
  std::string mid;
  const std::string mcmd = shellQuote(o.sbatch) + " --parsable" + (o.slurm_wait ? " --wait" : "") +
                           " --dependency=afterok:" + id + " " + shellQuote((sdir / "merge.sbatch").string());
  rc = runCapture(mcmd, mid);
  while (!mid.empty() && (mid.back() == '\n' || mid.back() == ' ')) mid.pop_back();
  if (rc != 0) {
    std::cerr << "study: merge job " << (mid.empty() ? std::string("(not submitted)") : mid) << " failed (exit " << rc
              << "); see " << (sdir / "merge.log").string() << " and " << (sdir / "shard-*.log").string() << "\n";
    return kExitInternal;
  }
  if (o.slurm_wait)
    std::cout << "merge job " << mid << " done: " << o.out << "/study.csv, " << o.out << "/study.md\n";
  else
    std::cout << "submitted merge job " << mid << " (after " << id << "): writes " << o.out << "/study.csv, study.md, study.png\n";
  return kExitOk;
}

void reportOutputs(const design::StudyResult& r, const std::string& out, const std::vector<std::string>& warnings) {
  int feasible = 0;
  for (const auto& p : r.points) feasible += p.feasible ? 1 : 0;
  std::cout << "study " << r.spec.title << ": " << r.points.size() << " points, " << feasible << " certified, "
            << r.seconds << " s\n";
  std::cout << "wrote " << out << "/study.csv, " << out << "/study.md";
  bool png = true;
  for (const auto& w : warnings) {
    if (w.find("study.png") != std::string::npos) png = false;
  }
  if (png) std::cout << ", " << out << "/study.png";
  std::cout << "\n";
  for (const auto& w : warnings) std::cerr << "warning: " << w << "\n";
}

/// `type: envelope` (design/envelope_study.hpp): searches of full designs; no shards.
void runEnvelope(const StudyCliOptions& o, CommandContext& ctx) {
  if (!o.shard.empty() || o.slurm > 0)
    throw InputError(o.shard.empty() ? "--slurm" : "--shard", o.study, "envelope studies run in one process (no shards)");
  design::EnvelopeSpec spec = design::loadEnvelopeStudy(o.study);
  if (o.quick) design::makeEnvelopeQuick(spec);
  // A design takes seconds to minutes: on a terminal the bar, otherwise one line per design
  // started and finished (the bar's 10 % steps would leave a log silent for many minutes).
  const bool tty = isatty(fileno(stderr)) != 0;
  missions::ProgressBar bar(!o.quiet && tty);
  const auto t_start = std::chrono::steady_clock::now();
  const core::Budget budget(o.time_limit);
  const core::Budget::Scope scope(budget);
  const design::EnvelopeResult r = design::runEnvelopeStudy(
      spec, [&](int done, int total, const std::string& label) {
        if (o.quiet) return;
        if (tty) {
          bar.update(done, total, label);
          return;
        }
        const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
        char head[64];
        std::snprintf(head, sizeof head, "[envelope %7.1f s] %d/%d ", t, done, total);
        std::cerr << head << label << std::endl;
      });
  bar.finish();
  const auto warnings = design::writeEnvelopeOutputs(r, o.out);
  std::cout << "envelope " << spec.title << ": " << r.evaluations.size() << " designs, " << r.seconds << " s\n";
  for (const auto& p : r.points) {
    std::string label;
    for (std::size_t a = 0; a < spec.grid.size(); ++a)
      label += (a ? ", " : "") + spec.grid[a].parameter + "=" + p.values[a];
    for (const auto& sr : p.searches) {
      std::cout << "  " << (label.empty() ? "" : label + ": ") << design::toString(sr.search) << ": ";
      if (sr.found)
        std::cout << "certified at " << sr.certified_value;
      else
        std::cout << "not certified";
      if (!std::isnan(sr.failed_value)) std::cout << ", fails at " << sr.failed_value;
      std::cout << " (" << sr.designs << " designs)";
      if (sr.reason.rfind("incomplete", 0) == 0 || sr.reason.rfind("not run", 0) == 0)
        std::cout << " [" << sr.reason.substr(0, sr.reason.find(';')) << "]";
      std::cout << "\n";
    }
  }
  if (!r.stopped.empty()) std::cout << "stopped early: " << r.stopped << " (--time-limit " << o.time_limit << " s)\n";
  bool png = true;
  for (const auto& w : warnings) png = png && w.find("envelope.png") == std::string::npos;
  std::cout << "wrote " << o.out << "/envelope.csv, " << o.out << "/envelope.md" << (png ? ", " + o.out + "/envelope.png" : "")
            << "\n";
  for (const auto& w : warnings) std::cerr << "warning: " << w << "\n";
  ctx.exit_code = kExitOk;
}

void runStudyCommand(const StudyCliOptions& o, CommandContext& ctx) {
  // Regular file of bounded size, UTF-8, bounded nesting, before any YAML parser sees it (a
  // device such as /dev/zero would be read forever).
  core::checkYamlText(core::readInputFile(o.study, "study file"), o.study);
  if (missions::isHorizonStudy(o.study)) {
    ctx.exit_code = missions::runHorizonStudy(o.study, o.out, o.quiet, o.quick, std::cout, std::cerr, o.no_sets);
    return;
  }
  if (o.no_sets) throw InputError("--no-sets", o.study, "applies to horizon studies (type: horizon) only");
  if (design::isEnvelopeStudy(o.study)) {
    runEnvelope(o, ctx);
    return;
  }
  if (o.time_limit > 0) throw InputError("--time-limit", o.study, "applies to envelope studies (type: envelope) only");
  design::StudySpec spec = design::loadStudy(o.study);
  if (o.slurm > 0) {
    if (!o.shard.empty()) throw InputError("--shard", o.shard, "cannot be combined with --slurm (it sets the shards)");
    ctx.exit_code = submitSlurm(o);
    return;
  }
  const design::StudyShard shard = o.shard.empty() ? design::StudyShard{} : design::StudyShard::parse(o.shard);
  core::OutputDirectory od(o.out);  // written atomically, one writer at a time (decision 91)
  if (o.quick) {  // ctest quick mode: the ends of every axis, a coarse bisection
    for (auto& a : spec.grid)
      if (a.values.size() > 2) a.values = {a.values.front(), a.values.back()};
    if (spec.has_bisection)
      spec.bisection.tolerance = std::max(spec.bisection.tolerance, (spec.bisection.upper - spec.bisection.lower) / 4.0);
    spec.sample_check = 0;
  }
  missions::ProgressBar bar(!o.quiet);
  const design::StudyResult r = design::runStudy(
      spec, [&bar](int done, int total, const std::string& label) { bar.update(done, total, label); }, shard);
  bar.finish();
  design::writeStudyShard(r, od.path());
  if (shard.count > 1) {
    od.commit();
    std::cout << "study " << spec.title << ": shard " << shard.index << "/" << shard.count << ", " << r.points.size()
              << " of " << r.grid_points << " points, " << r.seconds << " s\nwrote " << o.out
              << "/study_shard.json (join the shards with `tubewalk study-merge DIR... --out OUT`)\n";
    ctx.exit_code = kExitOk;
    return;
  }
  const std::vector<std::string> warnings = design::writeStudyOutputs(r, od.path());
  od.commit();
  reportOutputs(r, o.out, warnings);
  ctx.exit_code = kExitOk;
}

}  // namespace

void registerStudyCommand(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<StudyCliOptions>();
  CLI::App* cmd = app.add_subcommand("study", "Feasibility study (grid sweeps and bisection over problem-file values), with `type: envelope` the certified envelope (full designs with tube sets), or with `type: horizon` the closed-loop horizon study");
  cmd->add_option("STUDY", o->study, "study YAML file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "output directory (study.csv, study.md, study.png)")->required();
  cmd->add_flag("-q,--quiet", o->quiet, "no progress bar");
  cmd->add_flag("--quick", o->quick, "quick mode (ctest): the ends of every grid axis, a coarse bisection; "
                                     "horizon studies: first and last horizon, 2 flights each");
  cmd->add_flag("--no-sets", o->no_sets,
                "horizon studies: design without tube sets and fly with the untightened constraints (not certified; "
                "stated in the table header)");
  cmd->add_option("--shard", o->shard,
                  "run only points p with p mod n = i (\"i/n\", 0 <= i < n) and write DIR/study_shard.json; join the "
                  "shards with `tubewalk study-merge`");
  cmd->add_option("--slurm", o->slurm,
                  "submit the study as a Slurm job array of N shards (sbatch --array=0-(N-1)) and a merge job that "
                  "depends on it; outputs in DIR as one run (docs/cluster.md)")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--sbatch-arg", o->sbatch_args, "extra #SBATCH line for both jobs, e.g. --sbatch-arg=--partition=short")
      ->take_all();
  cmd->add_flag("--slurm-wait", o->slurm_wait, "with --slurm: wait until the merge job has finished (sbatch --wait)");
  cmd->add_option("--sbatch", o->sbatch, "the sbatch program (default: sbatch on PATH)");
  cmd->add_option("--time-limit", o->time_limit,
                  "envelope studies: stop after this many seconds with the results so far (the running design is "
                  "stopped through its time budget and counts as not certified)")
      ->check(CLI::NonNegativeNumber);
  cmd->callback([o, &ctx] { runStudyCommand(*o, ctx); });

  struct MergeArgs {
    std::vector<std::string> dirs;
    std::string out;
  };
  auto m = std::make_shared<MergeArgs>();
  CLI::App* mc = app.add_subcommand(
      "study-merge", "Join the shards of `tubewalk study --shard i/n` into study.csv, study.md and study.png, byte for "
                     "byte as one unsharded run");
  mc->add_option("DIR", m->dirs, "output directories of the shards (each with study_shard.json)")
      ->required()
      ->check(CLI::ExistingDirectory);
  mc->add_option("--out", m->out, "output directory of the joined study")->required();
  mc->callback([m, &ctx] {
    const design::StudyResult r = design::mergeStudyShards(m->dirs);
    core::OutputDirectory od(m->out);  // decision 91
    const std::vector<std::string> warnings = design::writeStudyOutputs(r, od.path());
    od.commit();
    reportOutputs(r, m->out, warnings);
    ctx.exit_code = kExitOk;
  });
}

}  // namespace tubewalk::apps
