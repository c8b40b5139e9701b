#pragma once
/// @file design.hpp
/// The offline design of a problem (SPEC §3–5): per-node Jacobian polytopes, LMI (9) on the SDP
/// backend, the double-precision certificate, the infeasibility diagnosis and (optionally) the
/// tube sets, assembled into the design artifact. Library entry point for `tubewalk design`, the
/// studies, planning and missions.
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tubewalk/core/design_artifact.hpp"
#include "tubewalk/design/rci_bound.hpp"
#include "tubewalk/design/certificate.hpp"
#include "tubewalk/design/jacobian_polytope.hpp"
#include "tubewalk/design/ldi.hpp"
#include "tubewalk/design/lmi.hpp"
#include "tubewalk/graph/problem.hpp"

namespace tubewalk::design {

struct DesignRunOptions {
  bool compute_sets = true;          ///< also compute the tube sets (if the problem asks for them)
  std::optional<bool> common_q;      ///< overrides problem design.common_q
  std::optional<bool> diagnose;      ///< overrides problem design.diagnose
  std::optional<int> sample_check;   ///< overrides problem design.sample_check
  /// Progress lines ("node 7: parametric, 16 vertices"), e.g. for a verbose CLI; may be empty,
  /// then the lines go to the active progress sink (core/budget.hpp), if any.
  std::function<void(const std::string&)> log;
};

struct NodeReport {
  int id = 0;
  std::string enclosure;           ///< "parametric" | "interval"
  int vertices = 0;
  SampleCheckResult samples;       ///< sampling check of the polytope
  std::vector<std::string> group_descriptions;
};

/// LMI + certificate on plain data: success iff the certificate holds.
struct LmiDesign {
  LmiSolution lmi;
  CertificateResult certificate;
  [[nodiscard]] bool certified() const { return certificate.worst.holds; }
};
[[nodiscard]] LmiDesign designLmi(const std::vector<LmiNode>& nodes, const LmiOptions& options, SdpBackend& backend);

/// Tube-aware gains (design.tube_aware): LMI (9) plus the invariant-ellipsoid blocks of
/// TubeLmiOptions under each node's W (computeNodeDisturbance, no gain needed), solved for every
/// contraction of design.tube_contractions; the certified solve with the smallest ellipsoid
/// scale s wins. None certified: LMI (9) alone (found = false).
struct TubeGainResult {
  struct Try {
    double contraction = 0.0;
    bool certified = false;
    double scale = 0.0;      ///< s (E_k,ii ≤ s ΔX_i²)
    double trace_p = 0.0;    ///< Σ tr P_k
    /// Selection proxy (decision 130): max over nodes and states of the finite-sum minimal-RPI
    /// box of the node's nominal loop under its W, over ΔX (> 1: no tube of these gains fits).
    double tube_ratio = 0.0;
  };
  LmiDesign design;
  bool found = false;
  double contraction = 0.0;
  double lmi9_tube_ratio = 0.0;  ///< the proxy for the gains of LMI (9) alone
  std::vector<Try> tried;
  std::string summary;       ///< one line per contraction
};
[[nodiscard]] TubeGainResult designTubeAwareLmi(const graph::Problem& problem, const std::vector<NodeLdi>& ldi,
                                                const std::vector<LmiNode>& nodes, const LmiOptions& base,
                                                SdpBackend& backend);
/// Per node (ldi order) the symmetric half-widths max(|lower|, |upper|) of W_i.
[[nodiscard]] std::vector<VectorXd> nodeDisturbanceHalfWidths(const graph::Problem& problem,
                                                              const std::vector<NodeLdi>& ldi);

/// Which nodes (alone, with a self-loop) and which edges (i → j between two nodes feasible
/// alone, with their self-loops) make the LMI infeasible.
struct Diagnosis {
  std::vector<int> infeasible_nodes;
  std::vector<std::pair<int, int>> infeasible_edges;
  std::vector<std::string> reasons;  ///< one line per finding
  int solves = 0;
};
[[nodiscard]] Diagnosis diagnoseInfeasibility(const std::vector<LmiNode>& nodes, const LmiOptions& options,
                                              SdpBackend& backend);

struct DesignResult {
  core::DesignArtifact artifact;     ///< feasible == certificate holds
  std::vector<NodeLdi> ldi;          ///< per node, artifact.nodes order
  std::vector<LmiNode> lmi_nodes;    ///< LMI data (vertices, successors, L, R), same order
  std::vector<NodeReport> reports;   ///< same order
  LmiOptions lmi_options;            ///< as solved (scales filled in)
  LmiSize size;
  std::vector<std::string> warnings;
  bool sets_attempted = false;
  std::string sets_status;           ///< tube-set status word when attempted
  std::string sets_summary;          ///< summarizeTubeSets() text when attempted
  std::string tube_gains_summary;    ///< designTubeAwareLmi() lines when design.tube_aware
  /// Which gains the design uses: "LMI (9)", "tube-aware (contraction λ)" or, when
  /// design.tube_aware found no certified contraction with a smaller nominal tube bound than (9)
  /// alone (decision 130), "LMI (9) (tube-aware: none certified with a smaller tube)".
  std::string gains = "LMI (9)";
  /// TubeSetResult::rpi_lower_bound when the sets ran (max over coordinates of the minimal-RPI
  /// support / ΔX bound; > 1: no tube fits); NaN when they did not run.
  double rpi_lower_bound = std::numeric_limits<double>::quiet_NaN();
  /// Proved outer box of Z_x when the sets produced one (dimension 0 otherwise).
  core::Box rpi_box;
  /// When the tube sets ran and did not certify: the gain-independent bound (rci_bound.hpp,
  /// decision 148). kEmpty proves that no gains and no tube certify this problem.
  RciBoundResult rci_bound;
  double seconds = 0.0;              ///< whole design (without sets)
  /// Non-empty when a time limit (design.time_limit, sets.time_limit or the active budget of
  /// core/budget.hpp, e.g. `--time-limit`) ended a phase: which phase, what was certified, what
  /// not, and what to change. The design is then not certified (or its sets are not).
  std::string time_limit_stop;
  [[nodiscard]] bool certified() const { return artifact.feasible; }
};

/// LMI options of a problem: ε, γ, common-Q, objective, iteration limit and the scaling T_x, T_u
/// (explicit, or automatic: T_x = I, T_u,i = max over nodes of |ū_i| where that is > 0, else 1).
[[nodiscard]] LmiOptions lmiOptionsFor(const graph::Problem& problem);
/// Jacobian enclosure options of a problem.
[[nodiscard]] JacobianEnclosureOptions enclosureOptionsFor(const graph::Problem& problem);

/// The whole design of a problem. Throws InputError on bad options; an infeasible design is a
/// result (artifact.feasible = false with infeasible_nodes / infeasible_edges / diagnosis).
[[nodiscard]] DesignResult designProblem(const graph::Problem& problem, const DesignRunOptions& options = {});

struct TubeSetResult;
/// The certification chain of a design (issue 12, decision 51): the model family, the LMI
/// certificate re-proved in interval arithmetic, each part of W with its method, Z_x, the
/// tightening, X_f (invariance for the loops the QP can see, admissibility) and the QP's use of
/// the sets; `certified` only when every link is proved. `ts` null: designed without sets.
[[nodiscard]] core::CertificationReport certificationReport(const DesignResult& r, const TubeSetResult* ts);
/// The lines `tubewalk design` prints for it: one per link and the verdict.
[[nodiscard]] std::string summarizeCertification(const core::CertificationReport& c);

/// A short fixed-width table: one line per node (id, Θ, successors, vertices, samples, margin,
/// ‖K‖, tr P) and the totals (solver, size, certificate).
[[nodiscard]] std::string summarizeDesign(const DesignResult& r);

}  // namespace tubewalk::design
