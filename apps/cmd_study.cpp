// `tubewalk study STUDY.yaml --out DIR`: grid sweeps of problem-file values with bisection for the
// largest certified scale of chosen bounds; writes DIR/study.csv, study.md, study.png.
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "tubewalk/design/study.hpp"

namespace tubewalk::apps {
namespace {

struct StudyCliOptions {
  std::string study;
  std::string out;
  bool quiet = false;
};

/// One-line progress bar on stderr, redrawn in place on a terminal, plain lines otherwise.
class ProgressBar {
 public:
  explicit ProgressBar(bool enabled) : enabled_(enabled), tty_(isatty(fileno(stderr)) != 0) {}
  void update(int done, int total, const std::string& label) {
    if (!enabled_ || total <= 0) return;
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(static_cast<double>(done) / total * kWidth);
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.append(static_cast<std::size_t>(kWidth - filled), '-');
    std::string line = "[" + bar + "] " + std::to_string(done) + "/" + std::to_string(total) + " " + label;
    if (line.size() > 110) line.resize(110);
    if (tty_) {
      std::cerr << "\r" << line << "\033[K" << std::flush;
    } else if (done != last_) {
      std::cerr << line << "\n";
    }
    last_ = done;
  }
  void finish() {
    if (enabled_ && tty_) std::cerr << "\n";
  }

 private:
  bool enabled_;
  bool tty_;
  int last_ = -1;
};

void runStudyCommand(const StudyCliOptions& o, CommandContext& ctx) {
  const design::StudySpec spec = design::loadStudy(o.study);
  ProgressBar bar(!o.quiet);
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
  CLI::App* cmd = app.add_subcommand("study", "Feasibility study: grid sweeps and bisection over problem-file values");
  cmd->add_option("STUDY", o->study, "study YAML file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "output directory (study.csv, study.md, study.png)")->required();
  cmd->add_flag("-q,--quiet", o->quiet, "no progress bar");
  cmd->callback([o, &ctx] { runStudyCommand(*o, ctx); });
}

}  // namespace tubewalk::apps
