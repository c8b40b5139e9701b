#pragma once
/// @file progress.hpp
/// A small progress bar on stderr (Debian has no progress-bar package): redrawn in place on a
/// terminal, one line per 10 % otherwise (logs stay readable).
#include <cstdio>
#include <mutex>
#include <string>
#include <unistd.h>

namespace tubewalk::apps {

class ProgressBar {
 public:
  ProgressBar(std::string label, int total, bool enabled = true)
      : label_(std::move(label)), total_(total > 0 ? total : 1), enabled_(enabled), tty_(isatty(2) != 0) {}
  /// Thread-safe.
  void update(int done) {
    if (!enabled_) return;
    std::lock_guard<std::mutex> lock(mu_);
    const int pct = static_cast<int>(100.0 * done / total_);
    if (tty_) {
      if (pct == last_pct_ && done != total_) return;
      const int width = 30;
      const int fill = width * done / total_;
      std::string bar(static_cast<std::size_t>(fill), '#');
      bar.resize(width, '.');
      std::fprintf(stderr, "\r%s [%s] %3d%% (%d/%d)%s", label_.c_str(), bar.c_str(), pct, done, total_,
                   done == total_ ? "\n" : "");
    } else {
      if (pct / 10 == last_pct_ / 10 && done != total_) return;
      std::fprintf(stderr, "%s: %d%% (%d/%d)\n", label_.c_str(), pct, done, total_);
    }
    std::fflush(stderr);
    last_pct_ = pct;
  }

 private:
  std::string label_;
  int total_;
  bool enabled_, tty_;
  int last_pct_ = -1;
  std::mutex mu_;
};

}  // namespace tubewalk::apps
