#pragma once
/// @file sdp.hpp
/// Semidefinite programs in the LMI (dual) form
///   minimise cᵀy  subject to  F(y) = F_0 + Σ_i y_i F_i ⪰ 0,
/// F block diagonal with symmetric blocks, behind a backend interface (CSDP is the one shipped).
/// Matrices are given by their upper-triangle entries (row ≤ col, 0-based within the block); an
/// entry (r, c) with r ≠ c stands for both (r, c) and (c, r). Repeated entries are summed.
#include <memory>
#include <string>
#include <vector>

#include "tubewalk/core/types.hpp"

namespace tubewalk::design {

struct SdpEntry {
  int block = 0;
  int row = 0;  ///< ≤ col
  int col = 0;
  double value = 0.0;
};

struct SdpProblem {
  std::vector<int> block_sizes;
  VectorXd c;                                    ///< objective, size variableCount()
  std::vector<SdpEntry> constant;                ///< F_0
  std::vector<std::vector<SdpEntry>> coefficient;  ///< F_i per variable

  /// Appends a block of the given size; returns its index.
  int addBlock(int size);
  /// Appends a variable with objective coefficient `cost`; returns its index.
  int addVariable(double cost = 0.0);
  /// Adds v to F_0 at (r, c) of `block` (either triangle).
  void addConstant(int block, int r, int col, double v);
  /// Adds v to F_var at (r, c) of `block` (either triangle).
  void addCoefficient(int var, int block, int r, int col, double v);

  [[nodiscard]] int variableCount() const { return static_cast<int>(coefficient.size()); }
  [[nodiscard]] int blockCount() const { return static_cast<int>(block_sizes.size()); }
  [[nodiscard]] long long matrixDimension() const;  ///< Σ block sizes
  /// F(y) block `b` as a dense symmetric matrix.
  [[nodiscard]] MatrixXd evaluateBlock(int b, const VectorXd& y) const;
};

enum class SdpStatus {
  kOptimal,     ///< solved to tolerance
  kInaccurate,  ///< solved with reduced accuracy; y is the solver's best point
  kInfeasible,  ///< certificate that no y makes F(y) ⪰ 0
  kUnbounded,   ///< objective unbounded below
  kFailed,      ///< iteration limit, lack of progress or numerical failure; y is the best point
  kInvalid,     ///< malformed problem (sizes, empty)
};
[[nodiscard]] std::string toString(SdpStatus s);

struct SdpOptions {
  int max_iterations = 100;  ///< ≥ 1
  double tolerance = 1e-8;   ///< relative feasibility and gap tolerance, in (0, 1e-2]
  /// Prefix of the per-iteration progress lines sent to the active progress sink
  /// (core/budget.hpp; nothing is reported without an active budget). The active time budget
  /// also stops the solver (status kFailed, solver_status "... stopped: time limit").
  std::string label;
  /// Throws InputError naming the first violated rule (fields design.max_iterations, ...).
  void validate() const;
};

struct SdpSolution {
  SdpStatus status = SdpStatus::kFailed;
  std::string solver_status;  ///< the backend's own word, e.g. "csdp: 0 (solved)"
  VectorXd y;                 ///< size variableCount() (zeros when no point is available)
  double primal_objective = 0.0;
  double dual_objective = 0.0;  ///< cᵀy
  int iterations = 0;
  double seconds = 0.0;
};

class SdpBackend {
 public:
  virtual ~SdpBackend() = default;
  /// Never prints, never touches the working directory.
  [[nodiscard]] virtual SdpSolution solve(const SdpProblem& problem, const SdpOptions& options) = 0;
  [[nodiscard]] virtual std::string name() const = 0;
  /// True when solve() may run concurrently on one object (from several threads).
  [[nodiscard]] virtual bool threadSafe() const { return false; }
};

/// CSDP 6.2 (libsdp-dev), driven through its sdp() routine with parameters and print level 0
/// set in code (no param.csdp, no console output).
[[nodiscard]] std::unique_ptr<SdpBackend> makeCsdpBackend();

}  // namespace tubewalk::design
