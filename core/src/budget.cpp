#include "tubewalk/core/budget.hpp"

#include <atomic>
#include <cmath>
#include <cstdio>

namespace tubewalk::core {
namespace {
std::atomic<const Budget*> g_active{nullptr};

std::string seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", s);
  return buf;
}
}  // namespace

BudgetExceeded::BudgetExceeded(const std::string& where, double limit, double elapsed)
    : std::runtime_error("time limit of " + seconds(limit) + " s reached after " + seconds(elapsed) + " s in " + where),
      where_(where),
      limit_(limit),
      elapsed_(elapsed) {}

Budget::Budget(double s, Sink sink) : start_(std::chrono::steady_clock::now()), sink_(std::move(sink)) {
  limited_ = s > 0.0 && std::isfinite(s);
  limit_ = limited_ ? s : 0.0;
  deadline_ = limited_ ? start_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                      std::chrono::duration<double>(s))
                       : std::chrono::steady_clock::time_point::max();
}

double Budget::elapsed() const noexcept {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

bool Budget::expired() const noexcept { return limited_ && std::chrono::steady_clock::now() >= deadline_; }

void Budget::progress(const std::string& line) const {
  std::lock_guard<std::mutex> lock(mu_);
  last_ = line;
  if (sink_) sink_(line);
}

std::string Budget::lastProgress() const {
  std::lock_guard<std::mutex> lock(mu_);
  return last_;
}

void Budget::check(const std::string& where) const {
  if (expired()) throw BudgetExceeded(where, limit_, elapsed());
}

Budget::Scope::Scope(const Budget& b) noexcept : previous_(g_active.exchange(&b)) {}
Budget::Scope::~Scope() { g_active.store(previous_); }

const Budget* activeBudget() noexcept { return g_active.load(); }

void reportProgress(const std::string& line) {
  if (const Budget* b = g_active.load()) b->progress(line);
}

void checkBudget(const std::string& where) {
  if (const Budget* b = g_active.load()) b->check(where);
}

bool budgetExpired() noexcept {
  const Budget* b = g_active.load();
  return b != nullptr && b->expired();
}

std::string shortNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

}  // namespace tubewalk::core
