#pragma once
/// @file tube_sets.hpp
/// Tube sets of SPEC §5 for the linear difference inclusions of the nodes under their gains:
/// effective disturbance W_i = D ⊕ W_mm,i, the RPI error tube Z_x (template polyhedra with the
/// certified multiplicative inflation; ellipsoidal tube; Raković et al. 2005 for LTI), the
/// tightened constraints ΔX₋, ΔU₋ by support functions, and the terminal sets X_f (maximal
/// admissible invariant sets by pruned row growing, per node on the graph).
///
/// Error coordinates throughout: Δx = x − x_ref, the auxiliary law is Δu = ū − K e with
/// e = Δx − x̄ the deviation of the true error from the nominal one, so the closed loop of vertex
/// v of node i is Φ_{i,v} = A_{i,v} − B_{i,v} K_i and e⁺ ∈ Φ_{i,v} e ⊕ W_i.
///
/// All functions take an LP solver (core::LpSolver); a GlpkLpSolver (lp_glpk.hpp) is used for
/// batched LPs that share their constraints when it is the one passed in.
#include <string>
#include <vector>

#include "tubewalk/core/design_artifact.hpp"
#include "tubewalk/core/discretization.hpp"
#include "tubewalk/core/lp.hpp"
#include "tubewalk/core/sets.hpp"
#include "tubewalk/design/ldi.hpp"
#include "tubewalk/design/verify.hpp"
#include "tubewalk/graph/problem.hpp"

namespace tubewalk::design {

/// One node as the tube sets see it.
struct TubeNodeInput {
  NodeLdi ldi;                  ///< vertices (A_v, B_v) and nominal (A_i, B_i)
  MatrixXd K;                   ///< m×n gain, Δu = −K Δx
  MatrixXd P;                   ///< n×n terminal penalty (principal axes give template rows)
  std::vector<int> successors;  ///< N⁺(i), node ids (self-loop included)
  core::Box u_ref_range;        ///< range of u_ref(k) while the walk is at this node (m), absolute
  core::Box region;             ///< state box of the Jacobian polytope (absolute), for sampling
  core::Box input_region;       ///< input box of the Jacobian polytope (absolute), for sampling
  /// States x_ref may take while the walk is at this node (absolute). Empty: region ⊖ ΔX per
  /// coordinate (a coordinate narrower than 2 ΔX collapses to its centre), see referenceRegion().
  core::Box reference_region;
};

/// region ⊖ state_error per coordinate; coordinates where that is empty collapse to the centre.
[[nodiscard]] core::Box referenceRegion(const core::Box& region, const core::Box& state_error);

/// Plain-data input of computeTubeSets.
struct TubeSetInput {
  std::vector<TubeNodeInput> nodes;
  core::Box state_error;      ///< ΔX, error box (n)
  core::Box input_error;      ///< nominal input deviation box ū ∈ ΔU_nom for W_mm (m)
  core::Box input_limits;     ///< U, absolute input limits (m)
  core::Box disturbance;      ///< D, user box (n)
  std::vector<bool> angle_states;  ///< per state: wrap differences (may be empty)
  /// Names for messages (may be empty: then "state j" / "input j").
  std::vector<std::string> state_names, input_names;
  /// Design map and simulation plant for the sampled discretisation error; both null: skipped.
  const core::DiscreteModel* design_map = nullptr;
  const core::DiscreteModel* plant = nullptr;
  unsigned seed = 12345;      ///< sampling seed
};

/// How a bound was obtained; the certification report prints it. A design is certified by proof
/// only when no part of its chain is kSampled.
enum class BoundMethod {
  kAssumed,  ///< a user bound (the plant/model mismatch box D): an assumption, not a computation
  kProved,   ///< sound: exact analysis, or interval arithmetic with outward rounding
  kSampled,  ///< a sample bound, NOT sound
};
/// "given" | "proved" | "sampled" (the words of core::CertificationLink).
[[nodiscard]] std::string toString(BoundMethod m);

/// One Minkowski summand of a node's effective disturbance W_i, with its method.
struct WPart {
  std::string name;
  core::Box box;
  BoundMethod method = BoundMethod::kSampled;
  std::string detail;  ///< how it was bounded (one line)
};

/// Per-node result besides what goes into core::NodeDesign.
struct NodeTubeReport {
  int id = 0;
  core::Box disturbance_user;      ///< D
  /// Sampled discretisation-error change (design map vs plant): a diagnostic, in W only under
  /// sets.discretization_error: sampled (then W has a SAMPLED part).
  core::Box disturbance_sampled;
  core::Box model_mismatch;        ///< W_mm,i: vertex bound ∩ local bound (both sound)
  core::Box model_mismatch_vertex; ///< W_mm,i over the cell's vertices (modelMismatchBox)
  core::Box model_mismatch_local;  ///< W_mm,i from the local Jacobian variation (localModelMismatchBox; empty if not run)
  /// Proved box of the change of the discretisation error (provedDiscretizationErrorChange);
  /// zero when the design map is the plant map.
  core::Box discretization_change;
  std::string discretization_detail;  ///< how discretization_change was obtained
  /// Proved second-order linearisation remainder (provedLinearisationRemainder; empty if not
  /// run) and the two decompositions' sizes Σ_j width_j / ΔX_j (decision 140).
  core::Box linearisation_remainder;
  double linearisation_score = 0.0;
  double mean_value_score = 0.0;
  core::Box effective;             ///< W_i = Σ w_parts (D ⊕ discretisation-error change ⊕ W_mm,i)
  std::vector<WPart> w_parts;      ///< the summands of W_i with their methods
  VectorXd input_tightening;       ///< 2m [lower; upper] margins h_Z(∓K_iᵀ e_j)
  core::Box input_set;             ///< ΔU₋,i for X_f: ū with u_ref + ū ∈ U ⊖ K_i Z_x ∀ u_ref in range
  /// sets.tube: per_node (decision 131): Z_i = {H e ≤ c_i} (H of sets.rpi); empty with a common tube.
  core::HPolytope tube;
  core::Box tube_box;              ///< proved bounding box of the node's tube (Z_i, or Z_x when common)
  core::HPolytope tightened_state; ///< per_node: ΔX₋,i = ΔX ⊖ Z_i (empty with a common tube)
  /// This node's minimal-RPI lower bound over ΔX (worst coordinate; 0 without a self-loop).
  double rpi_lower_ratio = 0.0;
  core::HPolytope terminal_set;    ///< X_f(i), error coordinates
  int terminal_rows = 0;
  bool terminal_invariant = false;  ///< LP check Φ X_f(i) ⊆ X_f(j) ∀ j, v
  bool terminal_admissible = false; ///< X_f(i) ⊆ ΔX₋ and −K_i X_f(i) ⊆ ΔU₋,i
  double terminal_worst_violation = 0.0;  ///< of that LP check; NaN for alpha Z_x (proved only, decision 161)
  bool terminal_nonempty = false;
  bool terminal_bounded = false;
  core::Box terminal_box;          ///< bounding box of X_f(i)
  /// 0: X_f(i) is the maximal admissible invariant set; > 0: X_f(i) = terminal_scale · Z_x
  /// (scaledTubeTerminalSets, used when the maximal set hit its row cap).
  double terminal_scale = 0.0;
};

/// The proved checks of the stored sets (verify.hpp, decision 51).
struct TubeSetProof {
  double slack_required = 0.0;      ///< relative slack every proved row must keep
  double w_inflation_rel = 0.0;     ///< W boxes widened by rel·|end| + abs before the proofs
  double w_inflation_abs = 0.0;
  verified::CheckResult rpi;        ///< Z_x RPI for every node's vertex loops and W_i
  double rpi_inflation = 0.0;       ///< Z_x = (1 + this) × the LP-certified set
  bool terminal_all_vertices = true;  ///< X_f proved for every vertex loop (false: nominal loop only)
  std::string terminal_method;      ///< maximal λ-contractive set, or scaled tube
  struct Terminal {
    verified::CheckResult invariance;  ///< Φ_{i,v} X_f(i) ⊆ X_f(j) ∀ j ∈ N⁺(i), v
    verified::CheckResult admissible;  ///< X_f(i) ⊆ ΔX₋ ∩ {−K_i x ∈ ΔU₋,i}
  };
  Terminal terminal;
};

enum class TubeSetStatus { kCertified, kNotCertified, kInfeasible };
[[nodiscard]] std::string toString(TubeSetStatus s);

struct TubeSetResult {
  TubeSetStatus status = TubeSetStatus::kNotCertified;
  core::TubeSets sets;             ///< to store in DesignArtifact::sets
  std::vector<NodeTubeReport> nodes;
  // RPI facts
  int rpi_iterations = 0;
  double rpi_tau = 0.0;            ///< max(F(c) − c) at the last iterate
  double rpi_mu = 0.0;             ///< inflation factor applied
  double rpi_worst_violation = 0.0;  ///< max(F(c*) − c*) of the certified set (≤ 0: RPI)
  bool rpi_certified = false;      ///< proved (proof.rpi.holds)
  bool rpi_lp_certified = false;   ///< the floating-point LP check max(F(c) − c) ≤ 0
  TubeSetProof proof;
  core::Box rpi_box;               ///< bounding box of Z_x
  VectorXd rpi_lower_support;      ///< per state: max over nodes and signs of the minimal-RPI support
  double rpi_lower_bound = 0.0;    ///< max_j (support of a minimal RPI set in ±e_j) / ΔX bound_j (> 1: infeasible)
  double ellipsoid_rho = 0.0;      ///< ellipsoidal tube {eᵀ P e ≤ ρ}, common over nodes (0: none)
  bool ellipsoid_valid = false;
  double seconds = 0.0;
  std::string message;             ///< offending constraint / reason when not certified
};

/// Everything but the design map/plant from a problem and a solved design: ΔX, ΔU_nom, U, D from
/// problem.bounds; per node the LDI, K, P, successors, regions from the graph and u_ref range =
/// the node's ū_i (a point: the terminal state is near the node's steady state). `ldi` and
/// `designs` are in the same order. The design map / plant pointers stay null (set them to
/// sample the discretisation error; see makePlantFor).
[[nodiscard]] TubeSetInput tubeSetInputFor(const graph::Problem& problem, const std::vector<NodeLdi>& ldi,
                                           const std::vector<core::NodeDesign>& designs);
/// The simulation plant the sampled discretisation error is measured against: the problem's
/// continuous model under RK4 with max(4, substeps) sub-steps at the problem's T_s.
[[nodiscard]] core::DiscreteModel makePlantFor(const graph::Problem& problem);

/// Step 1 of computeTubeSets for node i: W_i = D ⊕ (change of the discretisation error) ⊕ W_mm,i,
/// each part with its method (rep.w_parts), into rep (id, model_mismatch*, discretization_change,
/// disturbance_sampled, effective). Needs no gain: in.nodes[i].K may be empty.
void computeNodeDisturbance(const TubeSetInput& in, std::size_t i, const graph::SetOptions& opt, NodeTubeReport& rep);

/// Computes W_i, Z_x, ΔX₋, ΔU₋ and X_f(i) and checks every one of them.
/// Fills result.sets and, through applyTubeSets, the per-node fields of the artifact.
/// Never throws for an infeasible or uncertifiable design: the status says it.
[[nodiscard]] TubeSetResult computeTubeSets(const TubeSetInput& in, const graph::SetOptions& opt,
                                            core::LpSolver& lp);

/// Writes the per-node set fields (disturbance, terminal_set, input_tightening) into
/// artifact.nodes (matched by id) and `r.sets` into `artifact.sets`.
void applyTubeSets(const TubeSetResult& r, core::DesignArtifact& artifact);

/// Rows, widths per coordinate, certification results: the lines `tubewalk design` prints.
[[nodiscard]] std::string summarizeTubeSets(const TubeSetResult& r, const std::vector<std::string>& state_names);

// ---------------------------------------------------------------------------------------------
// Building blocks (public for tests and the CLI).

/// Closed loops Φ_{i,v} = A_v − B_v K (all vertices of one node).
[[nodiscard]] std::vector<MatrixXd> closedLoops(const NodeLdi& ldi, const MatrixXd& K);

/// Exact box bound of (A − A') x̄ + (B − B') ū over x̄ ∈ X, ū ∈ U, (A, B) in the polytope and
/// (A', B') the Jacobian the prediction uses: any point of the polytope (the QP linearises at the
/// reference, SPEC §3) unless `nominal_only`, then the nominal (A_i, B_i). The bound is a max of
/// convex functions over vertices (pairs), hence exact for the box.
[[nodiscard]] core::Box modelMismatchBox(const NodeLdi& ldi, const core::Box& X, const core::Box& U,
                                         bool nominal_only = false);

/// Facts of localModelMismatchBox.
struct LocalMismatchInfo {
  long boxes = 0;             ///< sub-boxes of the reference region evaluated
  std::vector<int> pieces;    ///< split count per coordinate (n states, then m inputs)
  double worst_entry = 0.0;   ///< largest |J_segment − J_ref| entry bound
};

/// Sound box bound of the model-mismatch term of the tube, W_mm = (J̄ − J_ref) [x̄; ū], where the
/// QP predicts with J_ref = ∂f(x_ref, u_ref) and the error obeys the mean Jacobian J̄ of the
/// segment from (x_ref, u_ref) to (x_ref + Δx, u): x_ref ∈ ref_states, u_ref ∈ ref_inputs,
/// Δx ∈ state_error, u ∈ input_limits; x̄ ∈ Xbar, ū ∈ Ubar. The reference box is split into
/// sub-boxes along the coordinates the Jacobian depends on (pieces of a quarter of the deviation
/// width, at most `max_boxes` sub-boxes); per sub-box the entry-wise interval enclosures of J over
/// the sub-box and over the segment box bound J̄ − J_ref, and the interval product with [x̄; ū]
/// bounds each row. First order in ΔX where the vertex bound (modelMismatchBox) is first order
/// in the cell width. With a plant correction, J is the corrected Jacobian J + Σ φ_j C_j (its
/// enclosure over a box adds correctionBounds), the one the polytope and the prediction use.
/// With `input_deviation` (ΔU, the box of u − u_ref that the tightening keeps) the segment's
/// input lies in u_ref ⊕ ΔU instead of anywhere in input_limits.
[[nodiscard]] core::Box localModelMismatchBox(const core::DiscreteModel& map, const core::Box& ref_states,
                                              const core::Box& ref_inputs, const core::Box& state_error,
                                              const core::Box& input_limits, const core::Box& Xbar,
                                              const core::Box& Ubar, int max_boxes = 20000,
                                              LocalMismatchInfo* info = nullptr,
                                              const MatrixXd* correction = nullptr,
                                              const core::Box* input_deviation = nullptr);

/// Sampled box of the change of the discretisation error δ = f_plant − f_design between the
/// reference point and the perturbed point: δ(x_ref + Δx, u_ref + Δu) − δ(x_ref, u_ref), with
/// x_ref ∈ ref_states, u_ref ∈ ref_inputs, Δx ∈ state_error, Δu ∈ input_deviation (u clipped to
/// input_limits). This is what enters the error dynamics when the reference obeys the plant
/// (planned with RK4): δ at the reference itself is in the reference, not in the error.
/// NOT sound: a sample bound, widened by 10 %.
[[nodiscard]] core::Box sampledDiscretizationErrorChange(
    const core::DiscreteModel& design_map, const core::DiscreteModel& plant, const core::Box& ref_states,
    const core::Box& ref_inputs, const core::Box& state_error, const core::Box& input_deviation,
    const core::Box& input_limits, int samples, unsigned seed, const std::vector<bool>& angle_states);

/// Whether two discrete maps are the same function (same continuous model and parameters, method,
/// sub-steps and sample time): then their discretisation error is identically 0.
[[nodiscard]] bool sameDiscreteMap(const core::DiscreteModel& a, const core::DiscreteModel& b);

/// Facts of provedDiscretizationErrorChange.
struct DiscretizationErrorInfo {
  bool same_map = false;     ///< the maps are equal: the bound is exactly 0
  long boxes = 0;            ///< sub-boxes of the reference region evaluated
  std::vector<int> pieces;   ///< split count per coordinate (n states, then m inputs)
};

/// PROVED box of the same quantity as sampledDiscretizationErrorChange, the change of
/// δ = f_plant − f_design between the reference and the perturbed point,
///   δ(x_ref + Δx, u) − δ(x_ref, u_ref) = (∫₀¹ ∂δ(ξ_ref + sΔξ) ds) Δξ,  Δξ = (Δx, u − u_ref),
/// with x_ref ∈ ref_states, u_ref ∈ ref_inputs, Δx ∈ state_error, u − u_ref ∈ input_deviation
/// (u in input_limits). The reference box is split into sub-boxes along the coordinates ∂δ depends
/// on (at most `max_boxes`), the segment into 8 pieces; per piece ∂δ is enclosed by forward-mode
/// derivatives in interval arithmetic with outward rounding over the piece's box (the sub-box
/// moved by the piece's share of the deviation, inputs intersected with U), and the interval
/// product of the mean with the deviation box bounds each row; the accumulated double sums are
/// widened by 1e-13 of their absolute sums. Exactly 0 when sameDiscreteMap(design_map, plant).
/// With a plant correction (NodeLdi::correction, decision 106) the bound is of the change of
/// the remainder: per piece the sound enclosure of Σ φ_j C_j (correctionBounds) is subtracted
/// from that of ∂δ, because the corrected polytope already holds the fitted part.
[[nodiscard]] core::Box provedDiscretizationErrorChange(const core::DiscreteModel& design_map, const core::DiscreteModel& plant,
                                                        const core::Box& ref_states, const core::Box& ref_inputs,
                                                        const core::Box& state_error, const core::Box& input_deviation,
                                                        const core::Box& input_limits, int max_boxes = 4000,
                                                        DiscretizationErrorInfo* info = nullptr,
                                                        const MatrixXd* correction = nullptr);

/// Facts of provedLinearisationRemainder.
struct LinearisationRemainderInfo {
  long boxes = 0;               ///< reference sub-boxes evaluated
  std::vector<int> pieces;      ///< split count per coordinate (n states, then m inputs)
  core::Box first_order;        ///< hull of the first-order halves g(ξ_ref) Δξ
  core::Box second_order;       ///< hull of the curvature halves ½ Δξᵀ ∂²f_plant Δξ
  bool finite = true;           ///< false: a model function without second derivative on a box
};

/// PROVED box of the whole linearisation remainder of the error dynamics with the prediction's
/// own Jacobian as the polytope member (decision 140):
///   w = f_plant(ξ_ref + Δξ) − f_plant(ξ_ref) − J_pred(ξ_ref) Δξ,   Δξ = (Δx, u − u_ref),
/// so that e⁺ = Φ(J_pred(ξ_ref)) e + w (+ D), Φ(J_pred(ξ_ref)) a member of the node's closed-loop
/// polytope (the QP predicts with J_pred at the reference, which lies in the polytope). J_pred is
/// the design map's Jacobian plus, with a plant correction, Σ φ_j C_j. By Taylor's theorem with
/// integral remainder w = g(ξ_ref) Δξ + ∫₀¹ (1 − s) Δξᵀ ∂²f_plant(ξ_ref + sΔξ) Δξ ds, g = ∂f_plant −
/// J_pred: per reference sub-box (split as provedDiscretizationErrorChange does) g is enclosed by
/// forward-mode interval derivatives and the correction's sound enclosure, ∂²f_plant over the
/// segment box by second-order forward mode in interval arithmetic (core::IntervalHessian), and
/// the two halves are summed per sub-box. It replaces the pair "discretisation-error change ⊕ W_mm"
/// of the mean-Jacobian decomposition, which bounds the same error dynamics with another member
/// of the polytope; x_ref ∈ ref_states, u_ref ∈ ref_inputs, Δx ∈ state_error, u − u_ref ∈
/// input_deviation, u ∈ input_limits. Infinite entries when a model function has no second
/// derivative somewhere on a segment box (|·|, min, max at a kink).
[[nodiscard]] core::Box provedLinearisationRemainder(const core::DiscreteModel& design_map, const core::DiscreteModel& plant,
                                                     const core::Box& ref_states, const core::Box& ref_inputs,
                                                     const core::Box& state_error, const core::Box& input_deviation,
                                                     const core::Box& input_limits, int max_boxes = 4000,
                                                     LinearisationRemainderInfo* info = nullptr,
                                                     const MatrixXd* correction = nullptr);

/// Sampled box of f_design(x, u) − f_plant(x, u) over x ∈ X, u ∈ U (NOT sound: a sample bound).
[[nodiscard]] core::Box sampledDiscretizationError(const core::DiscreteModel& design_map,
                                                   const core::DiscreteModel& plant, const core::Box& X,
                                                   const core::Box& U, int samples, unsigned seed,
                                                   const std::vector<bool>& angle_states);

/// Template directions: ±e_i, ± rows of each K, ± principal axes of each P, ± user directions
/// (normalised, duplicates removed). Rows of the returned matrix.
[[nodiscard]] MatrixXd templateDirections(Index n, const std::vector<MatrixXd>& gains,
                                          const std::vector<MatrixXd>& penalties,
                                          const std::vector<VectorXd>& extra);

/// Result of the template RPI iteration.
struct RpiResult {
  core::HPolytope set;        ///< {T e ≤ c*}
  bool certified = false;     ///< F(c*) ≤ c* checked by LP for every Φ
  int iterations = 0;
  double tau = 0.0;
  double mu = 0.0;
  double worst_violation = 0.0;  ///< max_j F(c*)_j − c*_j
  std::string method;            ///< which scheme produced the certified set
  std::string message;
};

/// Template RPI set common to all nodes for e⁺ ∈ Φ_{i,v} e ⊕ W_i (any node i may follow any):
///   F_j(c) = max_i [max_v max_{Te≤c} t_jᵀ Φ_{i,v} e + h_{W_i}(t_j)],  c ← F(c) from c⁰ = max_i h_{W_i}(T),
/// stopped when the inflation μ = τ / (min_{i,j} h_{W_i}(t_j) − τ), τ = max(F(c) − c), is ≤
/// `mu_target` or after `max_iterations`; c* = (1 + μ) c, then F(c*) ≤ c* is verified by LP.
/// `closed_loops[i]` are node i's Φ_{i,v}, `w_support[i]` the values h_{W_i}(t_j) per row j.
/// When the fixed-point iteration has not settled after 20 iterations and the solver is GLPK,
/// policy iteration on the LP multipliers is tried (each of its iterates is RPI by weak duality);
/// the result is LP-checked either way.
[[nodiscard]] RpiResult templateRpi(const MatrixXd& T, const std::vector<std::vector<MatrixXd>>& closed_loops,
                                    const std::vector<VectorXd>& w_support, int max_iterations, double mu_target,
                                    core::LpSolver& lp);

/// max_j (F_j(c) − c_j) for S = {T e ≤ c}: ≤ 0 means S is RPI for every node's inclusion.
[[nodiscard]] double rpiViolation(const core::HPolytope& S, const std::vector<std::vector<MatrixXd>>& closed_loops,
                                  const std::vector<VectorXd>& w_support, core::LpSolver& lp);

/// Result of the per-node template RPI iteration (sets.tube: per_node, decision 131).
struct PerNodeRpiResult {
  std::vector<VectorXd> offsets;  ///< c_i per node index: Z_i = {T e ≤ c_i}
  bool certified = false;         ///< F(c*) ≤ c* on every edge, checked by LP
  int iterations = 0;
  double tau = 0.0;
  double mu = 0.0;
  double worst_violation = 0.0;   ///< max over edges (i, j) and rows of F_j(c*) − c*_j
  std::string method;
  std::string message;
};

/// Per-node template RPI family Z_i = {T e ≤ c_i} on a graph (one template T for every node):
///   F_j(c)_r = max over in-edges (i, j) of [max_v max_{T e ≤ c_i} t_rᵀ Φ_{i,v} e + h_{W_i}(t_r)],
/// c_j ← max(c_j, F_j(c)) from c⁰_j = max over in-edges of h_{W_i}(T) (a node without in-edge keeps
/// its own h_{W_j}(T)); stopped when μ = τ / (h_min − τ) ≤ mu_target, τ = max(F(c) − c), then
/// c* = (1 + μ) c (the inflation rule of templateRpi holds per edge since F is positively
/// homogeneous in the c_i), with the extrapolated outer bounds of templateRpi tried at 15, 30, 60, …
/// iterations. Then Φ_{i,v} Z_i ⊕ W_i ⊆ Z_j for every edge is LP-checked. `successors[i]` are node
/// indices (self-loops included). On a complete graph with self-loops the fixed point is the
/// common tube of templateRpi.
[[nodiscard]] PerNodeRpiResult templateRpiPerNode(const MatrixXd& T, const std::vector<std::vector<MatrixXd>>& closed_loops,
                                                  const std::vector<VectorXd>& w_support,
                                                  const std::vector<std::vector<int>>& successors, int max_iterations,
                                                  double mu_target, core::LpSolver& lp);

/// max over edges (i, j), rows r of [max_v h_{Z_i}(Φ_{i,v}ᵀ t_r) + h_{W_i}(t_r)] − c_{j,r} (≤ 0: the
/// family is RPI along every edge); w_support[i] per row of T.
[[nodiscard]] double rpiViolationPerNode(const MatrixXd& T, const std::vector<VectorXd>& offsets,
                                         const std::vector<std::vector<MatrixXd>>& closed_loops,
                                         const std::vector<VectorXd>& w_support,
                                         const std::vector<std::vector<int>>& successors, core::LpSolver& lp);

/// Raković et al. 2005 outer ε-approximation of the minimal RPI set of e⁺ = Φ e + w, w ∈ W
/// (W a polytope containing 0 in its interior): F = (1 − α)⁻¹ ⊕_{k<s} Φ^k W. The set itself is
/// returned implicitly by its support function.
struct RakovicResult {
  int s = 0;
  double alpha = 0.0;
  bool converged = false;
  MatrixXd Phi;
  core::HPolytope W;
  /// h_F(d) = (1 − α)⁻¹ Σ_{k<s} h_W((Φ^k)ᵀ d).
  [[nodiscard]] double support(const VectorXd& d, core::LpSolver& lp) const;
};
[[nodiscard]] RakovicResult rakovicRpi(const MatrixXd& Phi, const core::HPolytope& W, double epsilon,
                                       core::LpSolver& lp, int max_s = 1000);

/// Ellipsoidal tube: the smallest ρ with {eᵀ P_j e ≤ ρ} ⊇ Φ_{i,v}{eᵀ P_i e ≤ ρ} ⊕ W_i for every node
/// i, successor j and vertex v, using the contraction λ = max ‖P_j^½ Φ P_i^-½‖ and
/// ρ^½ = w / (1 − λ), w = max over W_i corners of the P_j norm. valid = false when λ ≥ 1.
struct EllipsoidTube {
  bool valid = false;
  double rho = 0.0;
  double contraction = 0.0;
};
[[nodiscard]] EllipsoidTube ellipsoidalTube(const std::vector<TubeNodeInput>& nodes,
                                            const std::vector<core::Box>& w_boxes);

/// Options of the maximal admissible invariant set computation.
struct MoasOptions {
  int row_cap = 400;
  double redundancy_tol = 1e-9;  ///< a row is redundant if max over the set ≤ its bound + tol
  int max_rounds = 1000;
  /// LPs the growth may solve (candidate depths and re-tests, the prunes not counted) before it
  /// gives up with "LP budget … reached"; the callers then fall back (decision 108).
  long long max_lps = 2'000'000;
};

/// Result of the graph MOAS: one set per node.
struct MoasResult {
  std::vector<core::HPolytope> sets;  ///< same order as the node list given
  bool converged = false;             ///< growth stopped before the cap
  bool invariant = false;             ///< final LP check
  double worst_violation = 0.0;       ///< max over i, j, v, rows of h_{X(i)}(Φᵀ f_j) − g_j
  int rounds = 0;
  long long lps = 0;       ///< LPs of the growth (counted against MoasOptions::max_lps)
  long long warm_lps = 0;  ///< of all LPs on the growing sets, those the warm primal simplex answered
  std::string message;
};

/// Graph MOAS: largest family X(i) ⊆ C(i) (C(i) = {G_i x ≤ g_i}) with Φ_{i,v} X(i) ⊆ X(j) for all
/// vertices v of node i and successors j (indices into the given lists). Pruned row growing: each
/// new row (f, γ) of X(j) proposes (Φ_{i,v}ᵀ f, γ) to every predecessor i, kept when an LP shows
/// it is not redundant (a round's candidates deepest cut first, each against the rows kept before
/// it, in one warm-started LP per node; decision 48); at the end redundant rows are removed and
/// invariance is checked by LP on freshly loaded problems. A row cap or round limit ends with
/// converged = false and the sets as far as they grew.
/// For one node with a self-loop this is the MOAS of the LDI {Φ_v} (Gilbert–Tan / Pluymers).
[[nodiscard]] MoasResult graphMoas(const std::vector<core::HPolytope>& constraints,
                                   const std::vector<std::vector<MatrixXd>>& closed_loops,
                                   const std::vector<std::vector<int>>& successors, const MoasOptions& opt,
                                   core::LpSolver& lp);

/// max over i, j ∈ N⁺(i), loops v of node i and rows (f, g) of X(j) of h_{X(i)}(Φ_{i,v}ᵀ f) − g
/// (LPs on freshly loaded problems): ≤ 0 (up to rounding) means Φ_{i,v} X(i) ⊆ X(j) everywhere.
/// Indices as in graphMoas; +inf when an LP fails.
[[nodiscard]] double graphInvarianceViolation(const std::vector<core::HPolytope>& sets,
                                              const std::vector<std::vector<MatrixXd>>& closed_loops,
                                              const std::vector<std::vector<int>>& successors, core::LpSolver& lp);

/// Terminal sets from a certified RPI tube Z = {H e ≤ h} when the maximal admissible set is too
/// complex (decision 48): X(i) = α_i Z with α_C(i) = (1 − 10⁻⁵) min_r g_r / h_Z(f_r) the largest
/// scale that fits C(i) = {G_i x ≤ g_i}, and α_i = min of α_C(j) over the nodes j reachable from
/// i (i included). Z is RPI for every vertex of every node, so Φ Z ⊆ Z ⊖ W ⊆ Z and, Z being
/// a polytope containing 0, Φ(α_i Z) ⊆ α_i Z ⊆ α_j Z for every successor j: the family is
/// invariant along every walk of the graph for every vertex loop, not only the nominal one.
/// The result's invariant/worst_violation come from graphInvarianceViolation with the given
/// loops; empty sets (α ≤ 0) are reported in the message. lp_check = false skips that LP check
/// (invariant false, worst_violation NaN) for a caller that proves the family itself
/// (computeTubeSets runs verified::invarianceCheck, whose verdict alone decides; decision 161).
[[nodiscard]] MoasResult scaledTubeTerminalSets(const core::HPolytope& Z, const std::vector<core::HPolytope>& constraints,
                                                const std::vector<std::vector<MatrixXd>>& closed_loops,
                                                const std::vector<std::vector<int>>& successors, core::LpSolver& lp,
                                                std::vector<double>* scales = nullptr, bool lp_check = true);

/// Per-node variant (sets.tube: per_node, decision 131): X(i) = α_i Z_i, α_i = min of α_C(j) over the
/// nodes j reachable from i, α_C(j) the largest scale of Z_j inside C(j). Why it is invariant: the
/// tubes satisfy Φ_{i,v} Z_i ⊕ W_i ⊆ Z_j on every edge (i, j), so Φ_{i,v} Z_i ⊆ Z_j (0 ∈ W_i); Φ is
/// linear, so Φ_{i,v}(α_i Z_i) = α_i Φ_{i,v} Z_i ⊆ α_i Z_j; every node reachable from j is reachable
/// from i, so α_i ≤ α_j, and Z_j is convex with 0 ∈ Z_j, so α_i Z_j ⊆ α_j Z_j = X(j). The result is
/// LP-checked (graphInvarianceViolation; unless lp_check is false) and the caller proves it
/// (verified::invarianceCheck).
[[nodiscard]] MoasResult scaledTubeTerminalSets(const std::vector<core::HPolytope>& tubes,
                                                const std::vector<core::HPolytope>& constraints,
                                                const std::vector<std::vector<MatrixXd>>& closed_loops,
                                                const std::vector<std::vector<int>>& successors, core::LpSolver& lp,
                                                std::vector<double>* scales = nullptr, bool lp_check = true);

/// Removes rows that an LP shows redundant (keeps the first of duplicates). Empty set: unchanged.
[[nodiscard]] core::HPolytope removeRedundantRows(const core::HPolytope& S, core::LpSolver& lp,
                                                  double tol = 1e-9);

/// Support function of {H x ≤ h} in each row of D (rows are directions). Unbounded: +inf,
/// empty: −inf.
[[nodiscard]] VectorXd supportRows(const core::HPolytope& S, const MatrixXd& D, core::LpSolver& lp);

}  // namespace tubewalk::design
