#pragma once
/// @file progress.hpp
/// One-line progress bar on stderr (Debian has no progress-bar package): redrawn in place on a
/// terminal, one plain line per update otherwise (at most every 10 % for long runs). Thread-safe.
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <mutex>
#include <string>

namespace tubewalk::missions {

class ProgressBar {
 public:
  explicit ProgressBar(bool enabled) : enabled_(enabled), tty_(isatty(fileno(stderr)) != 0) {}
  void update(int done, int total, const std::string& label) {
    if (!enabled_ || total <= 0) return;
    std::lock_guard<std::mutex> lock(mu_);
    const int pct = static_cast<int>(100.0 * done / total);
    if (done == last_ || (!tty_ && total > 20 && pct / 10 == last_pct_ / 10 && done != total)) return;
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(static_cast<double>(done) / total * kWidth);
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.append(static_cast<std::size_t>(kWidth - filled), '-');
    std::string line = "[" + bar + "] " + std::to_string(done) + "/" + std::to_string(total) + " " + label;
    if (line.size() > 110) line.resize(110);
    if (tty_) {
      std::cerr << "\r" << line << "\033[K" << std::flush;
    } else {
      std::cerr << line << "\n";
    }
    last_ = done;
    last_pct_ = pct;
  }
  void finish() {
    std::lock_guard<std::mutex> lock(mu_);
    if (enabled_ && tty_ && last_ >= 0) std::cerr << "\n";
  }

 private:
  bool enabled_;
  bool tty_;
  int last_ = -1;
  int last_pct_ = -1;
  std::mutex mu_;
};

}  // namespace tubewalk::missions
