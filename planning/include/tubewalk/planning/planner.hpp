#pragma once
/// @file planner.hpp
/// The planning pipeline (SPEC §7): mission → certified cells (DESIGN.json or a cell list) →
/// optional OMPL kinodynamic path → Ipopt multiple-shooting refinement at T_s → core::Reference
/// (REF.csv) with its walk validated against the graph; and online replanning with a splice.
#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "tubewalk/core/design_artifact.hpp"
#include "tubewalk/core/reference.hpp"
#include "tubewalk/planning/kinodynamic.hpp"
#include "tubewalk/planning/mission.hpp"
#include "tubewalk/planning/trajectory_optimizer.hpp"

namespace tubewalk::planning {

enum class PlanStatus {
  kOk,               ///< reference produced and checked
  kInvalidStart,     ///< start inside an obstacle, below the floor, out of bounds or cells
  kInvalidGoal,      ///< goal likewise
  kNoPath,           ///< no path within the budget (none, or only an approximate one that Ipopt
                     ///< could not refine)
  kOptimizerFailed,  ///< Ipopt did not converge within its budget (or the result failed a check)
  kReferenceRefused, ///< the reference leaves the certified cells or breaks an edge (sample named)
};
[[nodiscard]] std::string toString(PlanStatus s);

/// Result of checking a reference against a mission (library checker used by apps and tests).
struct ReferenceCheck {
  bool ok = true;
  int sample = -1;               ///< first offending sample
  std::string message;
  double max_dynamics_residual = 0.0;   ///< RK4 at T_s
  double min_obstacle_clearance = std::numeric_limits<double>::infinity();  ///< min distance − margin
  double max_input_violation = 0.0;
  double max_state_violation = 0.0;
  /// max over samples of the distance of u_ref(k) outside referenceInputBox(node(k)).
  double max_input_error_violation = 0.0;
};

struct PlanResult {
  PlanStatus status = PlanStatus::kOptimizerFailed;
  std::string message;
  core::Reference reference;     ///< valid when status == kOk
  std::optional<KinoResult> kino;
  OcpResult ocp;
  ReferenceCheck check;
  std::vector<int> certified;    ///< node ids used
  /// Consistency warnings of the problem for this plan (referenceStateBounds), each
  /// `FILE:LINE: field: value: rule`; also appended to `message`.
  std::vector<std::string> warnings;
  double plan_seconds = 0.0;     ///< OMPL
  double refine_seconds = 0.0;   ///< Ipopt
};

/// Node ids the reference may visit: a design's nodes (all when it is feasible, otherwise those
/// with a gain and not listed infeasible), else the mission's `cells`, else every node of the
/// problem's graph. Throws InputError when the design does not belong to the mission's problem.
[[nodiscard]] std::vector<int> certifiedCells(const Mission& m, const core::DesignArtifact* design);

/// The bounds the reference must satisfy: mission state bounds ∩ the interval of contiguous
/// certified cells that contains the start's scheduling coordinate (one scheduling coordinate)
/// ∩ jacobian_ranges ⊖ ΔX (so that x_ref + Δx stays where the node polytopes hold).
/// jacobian_ranges ⊖ ΔX of a state can be degenerate (a point: range width = 2·state_error, as in
/// crazyflie_forward.yaml) or empty (narrower) (docs/decisions.md 47):
///  - without tube sets (`tube_sets` false): the state is not clipped; a warning
///    `FILE:LINE: bounds.jacobian_ranges.<state>: [lo, hi]: rule` is added to `warnings`;
///  - with tube sets: a point clips the state to it (the design's reference region is that point)
///    with the same warning; an empty set throws that InputError (no reference keeps x_ref + ΔX in
///    the Jacobian region: the tube problem is unusable).
[[nodiscard]] core::Box referenceStateBounds(const Mission& m, const std::vector<int>& certified, bool tube_sets = false,
                                             std::vector<std::string>* warnings = nullptr);

/// Box of reference inputs the tube design of problem `p` assumes at node `id`: u_center ± bounds.input_error
/// ∩ U (the design's sampled discretisation-error change, decisions 30, 42, 46).
[[nodiscard]] core::Box referenceInputBox(const graph::Problem& p, int id);

/// The first sample whose u_ref(k) leaves referenceInputBox(p, r.node[k]) by more than 1e-9 (samples at
/// nodes the problem does not have are skipped). Returns "" when none, else
/// "sample K (node I): input T = V: must lie in u_center ± input_error = [LO, HI] (bounds.input_error of
/// FILE): ..." and sets *sample.
[[nodiscard]] std::string referenceInputErrorViolation(const graph::Problem& p, const core::Reference& r,
                                                       int* sample = nullptr);

/// Checks dynamics (RK4 at T_s, ≤ 1e-6), input and state bounds, u_ref within u_center ± input_error of
/// its node (referenceInputBox), obstacle clearance and the walk (every node certified, every
/// consecutive pair an edge of the graph).
[[nodiscard]] ReferenceCheck checkReference(const Mission& m, const std::vector<int>& certified,
                                            const core::Reference& r);

/// Plans the mission. Never throws for an unreachable goal or a failed solve (status); throws
/// InputError for inconsistent input. Ipopt's input bounds are the mission's input bounds ∩
/// referenceInputBox of every certified node (and OMPL's planner.input_bounds likewise), so a
/// planned u_ref stays where the design's disturbance bound holds.
[[nodiscard]] PlanResult planMission(const Mission& m, const core::DesignArtifact* design = nullptr);

/// Budget of an online replan.
struct ReplanBudget {
  unsigned planner_iterations = 20000;
  double planner_seconds = 5.0;
  int optimizer_iterations = 200;
  double optimizer_seconds = 5.0;
  double min_duration = 1.0;     ///< s, duration bounds of the new segment
  double max_duration = 0.0;     ///< s; 0: the mission's max duration
  /// Wall-clock deadline of the Ipopt solve (OcpOptions::wall_deadline); unset: none.
  std::optional<std::chrono::steady_clock::time_point> wall_deadline;
  /// Ipopt settings of the replan (OcpOptions, decision 110); 0: the mission's optimizer settings.
  int block = 0;            ///< samples per shooting interval of the T_s-grid phase
  double tolerance = 0.0;   ///< Ipopt tol
  double mu_init = 0.0;     ///< Ipopt mu_init
  double bound_push = 0.0;  ///< Ipopt bound_push / bound_frac
  double constraint_tolerance = 0.0;  ///< Ipopt constr_viol_tol (≤ 1e-6: checkReference's)
};

/// Online replanning: at the first sample boundary k_s ≥ t_replan / T_s of `current`, plan from
/// (x_ref(k_s), u_ref(k_s)) to the hover goal (goal_x, goal_z) and splice: samples 0..k_s−1 of
/// `current`, then the new plan whose first sample equals x_ref(k_s), u_ref(k_s) exactly (no
/// jump in state or input; the dynamics hold across the splice). The result's reference is the
/// spliced one; its check covers the whole spliced reference.
[[nodiscard]] PlanResult replan(const Mission& m, const core::DesignArtifact* design, const core::Reference& current,
                                double t_replan, double goal_x, double goal_z, const ReplanBudget& budget = {});

/// replan() at a given splice sample k_s (issue 18): the same splice, from sample ks of `current`
/// (beyond its end, from its held last sample), Ipopt warm-started from `warm_start` when given
/// (no OMPL then; any length, resampled), else as the mission plans. The splice sample is copied
/// bit for bit from `current`. `certified` (optional) saves recomputing certifiedCells.
[[nodiscard]] PlanResult replanAtSample(const Mission& m, const core::DesignArtifact* design,
                                        const core::Reference& current, int ks, double goal_x, double goal_z,
                                        const ReplanBudget& budget = {}, const Trajectory* warm_start = nullptr,
                                        const std::vector<int>* certified = nullptr);

/// Writes a PNG (gnuplot, pngcairo): x–z path with obstacles, pitch with the cell boundaries,
/// inputs, velocities. Returns false (and a reason in `why`) when gnuplot is missing or fails.
bool writePlanPlot(const Mission& m, const core::Reference& r, const std::string& png_path, std::string* why = nullptr);

}  // namespace tubewalk::planning
