#pragma once
/// @file rci_bound.hpp
/// A gain-independent lower bound of the tube problem (issue 13, decision 148): the box outer
/// approximation of the largest robust control invariant family of the graph's LDI.
///
/// A certified design has per node a set Z_i ⊆ ΔX (Z_i = Z_x for a common tube) and a gain K_i
/// with −K_i Z_i ⊆ ΔU and (A_v − B_v K_i) Z_i ⊕ W_i ⊆ Z_j for every vertex v of node i and every
/// edge (i, j). So with u(e) = −K_i e, every e ∈ Z_i has an input u ∈ ΔU with
/// A_v e + B_v u ⊕ W_i ⊆ Z_j for all v and j: the family (Z_i) is robustly control invariant
/// for feedbacks that do not know the vertex (the chain's gains are per node), with the inputs
/// of RciNodeInput::input. Every such family
/// lies in the largest one, C_i = lim C_i^k,
///   C_i^0 = ΔX,  C_i^{k+1} = {e ∈ C_i^k : ∃ u ∈ ΔU ∀ v, j ∈ N⁺(i): A_v e + B_v u ⊕ W_i ⊆ C_j^k}.
/// This computes boxes B_i^k ⊇ C_i^k: B_i^{k+1} is the bounding box of
/// {e ∈ B_i^k : ∃ u ∈ ΔU ∀ v: A_v e + B_v u ∈ ∩_j B_j^k ⊖ W_i}, one LP per coordinate and sign,
/// each value replaced by a proved upper bound (weak duality with the LP's multipliers clipped
/// to ≥ 0, the residual bounded over the variables' box, interval arithmetic with outward
/// rounding; an infeasible LP by a Farkas multiplier checked the same way). When some B_i^k is
/// empty, no gains, no tube (common or per node) and no vertex-independent feedback certify the
/// problem: a proof that does not depend on the LMI (9) or on any design choice but ΔX, ΔU, W_i
/// and the polytope. A box that stops shrinking is only an outer bound of every tube (inconclusive).
#include <string>
#include <vector>

#include "tubewalk/core/sets.hpp"
#include "tubewalk/design/ldi.hpp"

namespace tubewalk::design {

struct TubeSetInput;
struct TubeSetResult;

struct RciNodeInput {
  int id = 0;
  std::vector<JacobianVertex> vertices;  ///< the node's polytope
  core::Box disturbance;                 ///< W_i (n)
  std::vector<int> successors;           ///< N⁺(i), node ids (self-loop included)
  /// The inputs the tube's feedback may use at this node, error coordinates (m, containing 0):
  /// ΔU ∩ (U − u_ref), what the chain's tightening needs −K_i Z_i inside.
  core::Box input;
};

struct RciBoundOptions {
  int max_iterations = 1000;
  /// Stop as converged when no bound moved by more than this fraction of its ΔX half-width.
  double tolerance = 1e-9;
};

enum class RciBoundStatus {
  kEmpty,           ///< proved: no robust control invariant family inside ΔX, ΔU
  kConverged,       ///< the boxes stopped shrinking: inconclusive (each tube lies inside them)
  kIterationLimit,  ///< max_iterations reached while still shrinking: inconclusive
  kTimeLimit,       ///< the active time budget ran out: inconclusive
  kNotRun,
};
[[nodiscard]] std::string toString(RciBoundStatus s);

struct RciBoundResult {
  RciBoundStatus status = RciBoundStatus::kNotRun;
  int iterations = 0;
  int empty_node = -1;          ///< id of the node proved empty first (kEmpty)
  int empty_state = -1;         ///< the coordinate that showed it (−1: an infeasible LP)
  std::string empty_reason;     ///< how it was shown
  std::vector<core::Box> boxes; ///< per node (input order) the last outer box (empty status: the last non-empty)
  std::vector<int> ids;         ///< node ids, input order
  std::vector<double> half_widths;  ///< ΔX half-widths (for the report)
  /// max over nodes and coordinates of 1 − (box half-width / ΔX half-width): how far the bound
  /// cut into ΔX (0: not at all).
  double shrink = 0.0;
  long lps = 0;
  long cached_lps = 0;  ///< of those, answered from GlpkLpSolver's basis cache
  double seconds = 0.0;
  [[nodiscard]] bool proved_empty() const { return status == RciBoundStatus::kEmpty; }
  /// One line for reports.
  [[nodiscard]] std::string summary(const std::vector<std::string>& state_names = {}) const;
};

/// The bound above. `state_error` is ΔX (error coordinates, containing 0). Nodes without
/// successors constrain nothing. Checks the active time budget each iteration.
[[nodiscard]] RciBoundResult robustControlInvariantBound(const std::vector<RciNodeInput>& nodes,
                                                         const core::Box& state_error,
                                                         const RciBoundOptions& options = {});

/// The bound of a tube-set problem as the chain poses it: the nodes' polytopes (`ldi`, in
/// `in.nodes` order), W_i as `ts` computed them (before the proofs' widening: a smaller W gives a
/// larger, still outer, bound), ΔX, and per node ΔU ∩ (U − u_ref). Not run (kNotRun) when `ts`
/// lacks a finite W for some node.
[[nodiscard]] RciBoundResult rciBoundOfTubeSets(const TubeSetInput& in, const std::vector<NodeLdi>& ldi,
                                                const TubeSetResult& ts, const RciBoundOptions& options = {});

}  // namespace tubewalk::design
