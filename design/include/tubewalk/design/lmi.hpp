#pragma once
/// @file lmi.hpp
/// LMI (9) of Kessler & Fagiano (SPEC §4) as an SDP, assembled on plain data: per node k its
/// Jacobian vertices, its out-neighbours N⁺(k) and its stage weights L_k, R_k. Variables per node
/// G_k (n×n), Y_k (m×n), Q_k, Z_k (symmetric); for every k, j ∈ N⁺(k) and vertex (A, B):
///   ┌ G_k + G_kᵀ − Q_k   (A G_k − B Y_k)ᵀ   (L_k^½ G_k)ᵀ   (R_k^½ Y_k)ᵀ ┐
///   │ A G_k − B Y_k       Q_j                 0              0           │ ⪰ ε I
///   │ L_k^½ G_k           0                   γ I_n          0           │
///   └ R_k^½ Y_k           0                   0              γ I_m       ┘
/// plus Q_k ⪰ ε I and [Z_k I; I Q_k] ⪰ 0; objective min Σ tr Z_k, or max t with Q_k ⪰ t I.
/// Everything is solved in scaled coordinates x̃ = T_x⁻¹ x, ũ = T_u⁻¹ u and mapped back:
/// K = T_u K̃ T_x⁻¹ (u = u_ref − K Δx), P = T_x⁻¹ Q̃⁻¹ T_x⁻¹.
#include <string>
#include <vector>

#include "tubewalk/core/types.hpp"
#include "tubewalk/design/ldi.hpp"
#include "tubewalk/design/sdp.hpp"
#include "tubewalk/design/sdp_sparse.hpp"

namespace tubewalk::design {

/// One node of the LMI, in physical units.
struct LmiNode {
  int id = 0;
  std::vector<JacobianVertex> vertices;  ///< polytope vertices (A n×n, B n×m)
  std::vector<int> successors;           ///< N⁺(k) as node ids (must be nodes of the same LMI)
  MatrixXd L;                            ///< n×n, symmetric ⪰ 0
  MatrixXd R;                            ///< m×m, symmetric ≻ 0
};

enum class LmiObjective { kTrace, kMinEigenvalue };

/// Which solver takes an SDP of LMI (9) (decision 125). kAuto: the backend (CSDP) for SDPs of up to
/// LmiOptions::sparse_min_variables variables, the sparse-Schur interior-point method of
/// sdp_sparse.hpp above (falling back to the backend when its point has a block eigenvalue of
/// F(y) below −ε/2, i.e. LMI (9) would hold with less than half its margin ε);
/// kBackend: always the backend; kSparse: always the sparse method (node-wise Q_k and the trace
/// objective; otherwise the backend). The certificate decides success on every path.
enum class LmiSolverPath { kAuto, kBackend, kSparse };

/// Tube-aware gains (issue 13), solveTubeGains: two convex stages.
///  1. Gains for small tubes: per node an ellipsoid ℰ_k = {e : eᵀ E_k⁻¹ e ≤ 1} with
///     Φ ℰ_k ⊕ W_k ⊆ ℰ_j for every successor j and vertex (W_k the box |w_i| ≤ w̄_{k,i}), by the
///     S-procedure with contraction λ and multipliers μ ≥ 0, λ + Σ μ_i ≤ 1, in Y_k = K_k E_k:
///       ┌ λ E_k             0                 (A E_k − B Y_k)ᵀ ┐
///       │ 0                 diag(μ_i / w̄_i²)  I_active          │ ⪰ 0
///       └ A E_k − B Y_k     I_activeᵀ         E_j              ┘
///     (coordinates with w̄_i = 0 dropped), E_k,ii ≤ s ΔX_i² and the input budget; minimise s.
///  2. The decrease condition of (9) for those gains: P_k − Φᵀ P_j Φ ⪰ L_k + K_kᵀ R_k K_k + ε I
///     for every (k, j, vertex), linear in P for fixed K; minimise Σ tr P_k.
/// s < 1: every ℰ_k fits in ΔX (√s of it per axis).
struct TubeLmiOptions {
  /// Input budget of the tube: √(K_r E_k K_rᵀ) ≤ input_fraction · input_error_r (the support of
  /// K ℰ_k; skipped when input_error is empty).
  VectorXd input_error;
  double input_fraction = 0.5;
  double contraction = 0.9;              ///< λ ∈ (0, 1)
  VectorXd state_error;                  ///< ΔX half-widths (n), > 0
  std::vector<VectorXd> disturbance;     ///< per node (input order): half-widths w̄ (n), ≥ 0
};

struct LmiOptions {
  double epsilon = 1e-6;  ///< strictness margin ε > 0 (scaled coordinates)
  double gamma = 1.0;     ///< γ_k ∈ (0, 1]
  bool common_q = false;  ///< Q_k = Q for every k
  LmiObjective objective = LmiObjective::kTrace;
  /// Solve the weakly connected components of the graph as separate SDPs (in parallel when the
  /// backend is thread-safe, and those on the sparse method in any case). Exact for node-wise
  /// Q_k with the trace objective (the SDP separates); ignored with common_q or the
  /// min-eigenvalue objective.
  bool decompose = true;
  LmiSolverPath path = LmiSolverPath::kAuto;
  int sparse_min_variables = 1000;  ///< kAuto: SDPs with more variables use the sparse method
  VectorXd state_scale;   ///< T_x diagonal (n, > 0); empty = identity
  VectorXd input_scale;   ///< T_u diagonal (m, > 0); empty = identity
  SdpOptions sdp;
  /// Throws InputError (fields design.epsilon, design.gamma, design.state_scale, ...).
  void validate(int n, int m) const;
};

/// Size of the SDP.
struct LmiSize {
  int nodes = 0;
  int lmi_blocks = 0;       ///< (k, j, vertex) blocks
  int lmi_block_size = 0;   ///< their size: 3n + m in LMI (9), n in the tube-aware gains' decrease stage
  int blocks = 0;           ///< all blocks (with the Q and Schur blocks)
  int variables = 0;
  long long dimension = 0;  ///< Σ block sizes
  int largest_component_variables = 0;  ///< variables of the largest SDP actually solved
};

struct LmiSolution {
  SdpStatus status = SdpStatus::kFailed;
  std::string solver;         ///< backend name or "sparse-ipm"; components on both: "csdp + sparse-ipm"
  std::string solver_status;
  int iterations = 0;
  double seconds = 0.0;
  /// Objective at the returned point, in scaled coordinates: Σ_k tr P_k (P_k = Q_k⁻¹ of the
  /// returned Q_k, the cost bound the design really has) for the trace objective; the solver's
  /// cᵀy otherwise.
  double objective = 0.0;
  double objective_solver = 0.0;      ///< cᵀy at the returned point (Σ tr Z_k; Z_k ⪰ P_k only to tolerance)
  double objective_dual_bound = 0.0;  ///< the backend's dual value (CSDP's primal tr(C X)): a lower bound
  /// min over the SDP blocks of λ_min(F_b(y)) at the returned point; F contains the −ε I margins,
  /// so < 0 means the point is not ε-feasible for (9) (the a-posteriori certificate decides).
  double min_block_eigenvalue = 0.0;
  std::vector<int> ids;       ///< node ids, order of the input
  std::vector<MatrixXd> K;    ///< per node, m×n, physical units
  std::vector<MatrixXd> P;    ///< per node, n×n, physical units
  bool solved_point = false;  ///< K and P hold a point returned by the solver
  LmiSize size;
  int components = 1;         ///< independent SDPs solved (LmiOptions::decompose)
  double tube_scale = 0.0;        ///< tube option: s of the solver's point (E_k,ii ≤ s ΔX_i²)
  std::vector<MatrixXd> tube_E;   ///< tube option: E_k per node, physical units
};

/// Weakly connected components of the LMI's graph (node indices into `nodes`, in input order;
/// components ordered by their first node). Unknown successor ids are ignored here.
[[nodiscard]] std::vector<std::vector<std::size_t>> lmiComponents(const std::vector<LmiNode>& nodes);

/// Builds the SDP (exposed for tests and benchmarks). Throws InputError on inconsistent data.
[[nodiscard]] SdpProblem buildLmiSdp(const std::vector<LmiNode>& nodes, const LmiOptions& options, LmiSize* size = nullptr);

/// The same SDP as buildLmiSdp (same variable layout and block order) in the low-rank form of
/// sdp_sparse.hpp, one variable group per node. Node-wise Q_k and the trace objective only
/// (std::invalid_argument otherwise); InputError on inconsistent data. variable_scale sv ≠ 1:
/// the equivalent SDP in G' = sv G, Y' = sv Y, Q' = sv Q, Z' = Z / sv (each block taken by a
/// congruence, so the feasible set is the same and the objective is Σ tr Z' = Σ tr Z / sv):
/// with sv near the size of P the blocks are balanced (Q ~ P⁻¹ is tiny next to γ I otherwise).
[[nodiscard]] StructuredSdp buildLmiStructured(const std::vector<LmiNode>& nodes, const LmiOptions& options,
                                               LmiSize* size = nullptr, double variable_scale = 1.0);

/// Solves LMI (9) and recovers K_k, P_k (per component when LmiOptions::decompose applies;
/// iterations is then the largest count of a component, seconds the wall time). Never throws for an infeasible LMI: see status and the
/// certificate (certificate.hpp), which alone decides success.
[[nodiscard]] LmiSolution solveLmi(const std::vector<LmiNode>& nodes, const LmiOptions& options, SdpBackend& backend);

/// Both stages of TubeLmiOptions on the LMI nodes (options: ε, scaling, SDP settings). K, P in
/// physical units; solved_point false when a stage failed (status/solver_status say which). The
/// certificate of (9) (certificate.hpp) alone decides success.
[[nodiscard]] LmiSolution solveTubeGains(const std::vector<LmiNode>& nodes, const LmiOptions& options,
                                         const TubeLmiOptions& tube, SdpBackend& backend);

/// Symmetric square root of a symmetric positive semidefinite matrix (eigen-decomposition;
/// negative eigenvalues below −1e-12·‖M‖ throw std::invalid_argument, smaller ones are clipped).
[[nodiscard]] MatrixXd symmetricSqrt(const MatrixXd& M);

}  // namespace tubewalk::design
