#pragma once
/// @file budget.hpp
/// Time budget and progress sink of an offline computation (design, tube sets, planning).
///
/// A Budget holds a wall-clock deadline (steady clock) and a progress sink. The offline code does
/// not take it as a parameter: a caller makes it the *active* budget of the process for a scope
/// (Budget::Scope), and the long loops call the free functions below:
///   - core::reportProgress("RPI iteration 12, tau = 3e-4") forwards a line to the active sink;
///   - core::checkBudget("tube sets: RPI") throws BudgetExceeded once the deadline has passed;
///   - core::budgetExpired() only asks (for code that must not throw, e.g. a solver callback).
/// With no active budget all three do nothing, so library users and tests are unaffected. The
/// active budget is process-wide (an atomic pointer), so worker threads (TBB) see it too; only one
/// budgeted computation should run at a time (the CLI runs one).
#include <chrono>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <string>

namespace tubewalk::core {

/// Thrown by checkBudget() when the active budget's deadline has passed.
class BudgetExceeded : public std::runtime_error {
 public:
  BudgetExceeded(const std::string& where, double limit, double elapsed);
  [[nodiscard]] const std::string& where() const noexcept { return where_; }
  [[nodiscard]] double limit() const noexcept { return limit_; }
  [[nodiscard]] double elapsed() const noexcept { return elapsed_; }

 private:
  std::string where_;
  double limit_;
  double elapsed_;
};

class Budget {
 public:
  using Sink = std::function<void(const std::string&)>;
  /// `seconds` ≤ 0 or infinite: no deadline. `sink` may be empty (silent).
  explicit Budget(double seconds = 0.0, Sink sink = {});

  [[nodiscard]] bool limited() const noexcept { return limited_; }
  [[nodiscard]] double limit() const noexcept { return limit_; }  ///< s (0 when unlimited)
  [[nodiscard]] double elapsed() const noexcept;                   ///< s since construction
  [[nodiscard]] bool expired() const noexcept;
  /// Forwards `line` to the sink (serialised) and remembers it as the last progress line.
  void progress(const std::string& line) const;
  /// The last line passed to progress() (for the reason given when the budget runs out).
  [[nodiscard]] std::string lastProgress() const;
  /// Throws BudgetExceeded(where, …) when expired.
  void check(const std::string& where) const;

  /// Makes `b` the process's active budget for the lifetime of the Scope (nests: restores the
  /// previous one on destruction).
  class Scope {
   public:
    explicit Scope(const Budget& b) noexcept;
    ~Scope();
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    const Budget* previous_;
  };

 private:
  bool limited_ = false;
  double limit_ = 0.0;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point deadline_;
  Sink sink_;
  mutable std::mutex mu_;
  mutable std::string last_;
};

/// The active budget, or nullptr.
[[nodiscard]] const Budget* activeBudget() noexcept;
/// Progress line to the active budget's sink (no-op without one).
void reportProgress(const std::string& line);
/// Throws BudgetExceeded when the active budget has expired (no-op without one).
void checkBudget(const std::string& where);
/// True when there is an active budget and it has expired. Never throws.
[[nodiscard]] bool budgetExpired() noexcept;
/// "%.3g" of v, for progress lines.
[[nodiscard]] std::string shortNumber(double v);

}  // namespace tubewalk::core
