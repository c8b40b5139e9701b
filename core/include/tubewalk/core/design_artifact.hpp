#pragma once
/// @file design_artifact.hpp
/// The design artifact (DESIGN.json, docs/design-format.md): everything the online half needs,
/// as plain data. Written by the design module, read by runtime, planning and the apps. All
/// matrices are in physical units, row-major nested lists in JSON.
#include <optional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "tubewalk/core/sets.hpp"
#include "tubewalk/core/types.hpp"

namespace tubewalk::core {

struct ModelDefinition;  // expression_model.hpp


inline constexpr int kDesignFormatVersion = 1;

/// How problem (10) treats x̄_{N_H}.
enum class TerminalMode { kSet, kSoft, kNone };
/// How problem (10) treats x̄_0: tube start Δx − x̄_0 ∈ Z_x, or x̄_0 = Δx.
enum class TubeStart { kPolytope, kFixed };
[[nodiscard]] std::string toString(TerminalMode m);
[[nodiscard]] std::string toString(TubeStart s);
[[nodiscard]] TerminalMode parseTerminalMode(const std::string& s);  ///< "set" | "soft" | "none"
[[nodiscard]] TubeStart parseTubeStart(const std::string& s);        ///< "polytope" | "fixed"

/// Online-problem settings (problem file section `mpc`).
struct MpcSettings {
  int horizon = 6;                          ///< N_H ≥ 1
  TerminalMode terminal = TerminalMode::kSet;
  TubeStart tube_start = TubeStart::kPolytope;
  double soft_l1 = 1e3;                     ///< ρ₁ of the soft terminal equality
  double soft_l2 = 1e4;                     ///< ρ₂
  int max_iterations = 30;                  ///< QP iteration budget
  double tolerance = 1e-6;                  ///< QP KKT tolerance
};

struct SolverInfo {
  std::string name;    ///< e.g. "csdp"
  std::string status;  ///< solver's own status word
  int iterations = 0;
  double seconds = 0.0;
};

/// Worst margin of the decrease certificate and where it occurs.
struct CertificateInfo {
  bool holds = false;
  double worst_margin = 0.0;  ///< min over (k, j, vertex) of λ_min(P_k − ΦᵀP_jΦ − L_k − K_kᵀR_kK_k)
  int node = -1;
  int successor = -1;
  int vertex = -1;
};

/// One link of the certification chain of a design (issue 12, decision 51).
struct CertificationLink {
  std::string name;    ///< e.g. "LMI decrease (9)", "W: discretisation-error change", "X_f invariance"
  /// "proved" (interval arithmetic / outward-rounded LP duality with the required slack),
  /// "given" (an assumption stated in the problem file), "sampled", "nominal-only",
  /// "not computed", "not enforced".
  std::string method;
  bool holds = false;  ///< the link's check passed (for "sampled": on its samples)
  double margin = 0.0; ///< its margin (meaning in `detail`)
  std::string detail;
  /// Holds and is proved ("given" is an assumption of the problem file, e.g. the box D).
  [[nodiscard]] bool proved() const { return holds && (method == "proved" || method == "given"); }
};

/// The whole chain: `certified` only when every link is proved.
struct CertificationReport {
  bool certified = false;
  std::string weakest;  ///< name of the first link that is not proved ("" when certified)
  std::vector<CertificationLink> links;
  /// Recomputes `certified` and `weakest` from the links.
  void close();
};

/// One part of a node's effective disturbance W_i (Minkowski summand), with how its bound was
/// obtained: "given" (a user bound, e.g. D), "proved" (sound: exact analysis or interval
/// arithmetic with outward rounding) or "sampled" (a sample bound, not sound).
struct DisturbancePart {
  std::string name;
  Box box;
  std::string method;
};

struct NodeDesign {
  int id = 0;
  VectorXd theta;               ///< Θ_i, scheduling coordinates of the linearisation centre
  Box cell;                     ///< cell C_i in scheduling coordinates
  std::vector<int> successors;  ///< N⁺(i), ids
  Box region;                   ///< state box the Jacobian polytope covers
  Box input_region;             ///< input box the Jacobian polytope covers
  VectorXd x_center;            ///< linearisation centre x̄_i (size n)
  VectorXd u_center;            ///< ū_i (size m)
  MatrixXd K;                   ///< m×n, u = u_ref − K Δx
  MatrixXd P;                   ///< n×n terminal penalty
  MatrixXd A, B;                ///< nominal Jacobians of the discrete map at the centre (corrected)
  /// Plant-map correction of the prediction Jacobians (jacobian_correction.hpp, decision 106):
  /// the matrices C_j stacked, (1 + p + m)·n rows × (n + m); empty: none. The runtime adds
  /// Σ_j φ_j(x_ref, u_ref) C_j to the design map's Jacobians at every reference point of the node.
  MatrixXd jacobian_correction;
  MatrixXd L, R;                ///< stage weights (n×n, m×m)
  int vertex_count = 0;
  double margin = 0.0;          ///< worst certificate margin of this node
  // Tube sets of this node (empty matrices when not computed).
  Box disturbance;              ///< W_i = D ⊕ W_mm,i (outer box)
  std::vector<DisturbancePart> disturbance_parts;  ///< the summands of W_i with their methods
  HPolytope terminal_set;       ///< X_f(i) in error coordinates
  VectorXd input_tightening;    ///< 2m: [lower margins; upper margins], max over K_i Z_x rows
  /// sets.tube = "per_node" (decision 131): offsets c_i of Z_i = {sets.rpi.H e ≤ c_i} (one per row
  /// of sets.rpi.H) and the node's tightened box ΔX₋,i = ΔX ⊖ Z_i. Empty with a common tube.
  VectorXd tube_offsets;
  HPolytope tightened_state;
};

/// Sets shared by all nodes (SPEC §5). Empty when the design ran with --no-sets.
struct TubeSets {
  bool computed = false;
  bool certified = false;
  /// "common": Z_x for every node; "per_node": each node's tube is {rpi.H e ≤ tube_offsets} and
  /// its tightened box its own (NodeDesign); rpi then holds the envelope {H e ≤ max_i c_i} and
  /// tightened_state ΔX ⊖ the envelope (decision 131).
  std::string tube = "common";
  HPolytope rpi;                ///< Z_x, error tube
  HPolytope state_constraints;  ///< ΔX
  HPolytope tightened_state;    ///< ΔX₋ = ΔX ⊖ Z_x
  Box input_limits;             ///< absolute U (not relative to u_ref)
  VectorXd input_tightening;    ///< 2m: [lower; upper] margins, max over all nodes
  /// ΔU: box of the applied input deviation u − u_ref (relative; dim 0: none). The runtime keeps
  /// the nominal ū inside ΔU ⊖ K_i Z_x (with the node's margins), so the applied input stays in ΔU
  /// whenever the error stays in Z_x (the disturbance bound W assumes that).
  Box input_error;
  double seconds = 0.0;
  std::string message;          ///< why not certified / which constraint is empty
};

struct DesignArtifact {
  int format_version = kDesignFormatVersion;
  std::string problem_hash;
  std::string problem_file;
  std::string model;                       ///< registry name
  std::vector<std::pair<std::string, double>> model_parameters;
  /// For a model written in YAML (expression_model.hpp): its definition, so that a process that
  /// reads the artifact can register and rebuild it (registerModelDefinition). Null otherwise.
  std::shared_ptr<const ModelDefinition> model_definition;
  double sample_time = 0.04;
  std::string discretization = "euler";   ///< design map: "euler" | "rk4"
  int substeps = 1;
  std::vector<std::string> state_names, input_names;
  std::vector<bool> angle_states;          ///< per state: on S¹
  std::vector<int> scheduling_states;      ///< state indices of the scheduling coordinates
  std::vector<bool> scheduling_wrap;       ///< per scheduling coordinate: S¹
  bool feasible = false;
  double objective = 0.0;             ///< LMI objective at the returned point (Σ tr P_k, scaled coordinates)
  double objective_solver = 0.0;      ///< the solver's own cᵀy at that point
  double objective_dual_bound = 0.0;  ///< the solver's dual value (a lower bound of the optimum)
  double lmi_min_block_eigenvalue = 0.0;  ///< min λ_min of the LMI blocks at the point (< 0: not ε-feasible)
  SolverInfo solver;
  CertificateInfo certificate;
  std::vector<int> infeasible_nodes;
  std::vector<std::pair<int, int>> infeasible_edges;
  std::string diagnosis;                   ///< human-readable reasons for infeasibility
  MpcSettings mpc;
  std::vector<NodeDesign> nodes;
  TubeSets sets;
  CertificationReport certification;

  /// Certified end to end: the certification report's verdict.
  [[nodiscard]] bool certified() const { return certification.certified; }
  /// Node by id; nullptr when absent.
  [[nodiscard]] const NodeDesign* node(int id) const;
};

/// Serialises to JSON text (pretty-printed).
[[nodiscard]] std::string toJson(const DesignArtifact& d);
/// Parses JSON text; throws InputError naming `source`, the key and the rule.
[[nodiscard]] DesignArtifact designFromJson(const std::string& text, const std::string& source = "DESIGN.json");
void writeDesignArtifact(const DesignArtifact& d, const std::string& path);
[[nodiscard]] DesignArtifact readDesignArtifact(const std::string& path);

}  // namespace tubewalk::core
