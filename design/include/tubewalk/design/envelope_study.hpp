#pragma once
/// @file envelope_study.hpp
/// Envelope study (issue 13, item 4; docs/study-format.md, "Envelope study"): for one problem,
/// the largest disturbance scale, the largest speed range and, for a ring, the coarsest cell count
/// for which the FULL design (Jacobian polytopes, LMI (9), tube sets, certification report)
/// certifies. Every evaluated design is recorded: certified, LMI feasible, sets feasible, the
/// minimal-RPI lower-bound ratio to ΔX, the tube half-widths and the weakest link / the reason.
///
///   type: envelope
///   title: paper's graph {7, 0, 1}
///   problem: ../problems/crazyflie_8cells_tube.yaml
///   disturbance: {lower: 0.1, upper: 10, tolerance: 0.05, log: true}  # × every bounds.disturbance entry
///   speed: {lower: 0.5, upper: 8, tolerance: 0.25}                    # × jacobian_ranges v_f, v_u
///   cells: {values: [8, 12, 16, 24, 32], use: [-1, 0, 1]}            # ring: n − 1, 0, 1
///   grid:                                                             # optional, multiplies all
///     - {parameter: design.tube_aware, values: [false, true]}
///
/// A scale search assumes monotonicity (certified at s ⇒ certified below s): it evaluates the
/// upper end, then the lower end, then bisects (linearly, or geometrically with `log: true`,
/// where the tolerance is relative: stop when upper/lower ≤ 1 + tolerance). The cell search
/// runs the counts in ascending order and stops at the first that certifies (`all: true`: runs
/// every count); it does not assume monotonicity.
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "tubewalk/design/study.hpp"

namespace tubewalk::design {

/// Bisection of one scale s in [lower, upper].
struct EnvelopeScaleSearch {
  bool enabled = false;
  double lower = 0.0;      ///< ≥ 0 (> 0 with log)
  double upper = 1.0;      ///< > lower
  double tolerance = 0.01; ///< absolute (linear) or relative (log), > 0
  bool log = false;        ///< geometric bisection
};

/// Coarsest ring: partition.cells from `values` (ascending) with partition.use from `use`.
struct EnvelopeCellSearch {
  bool enabled = false;
  std::vector<int> values;  ///< ascending cell counts, each ≥ 1
  std::vector<int> use;     ///< node ids relative to the count n: id < 0 means n + id; empty: all cells
  bool all = false;         ///< evaluate every count (default: stop at the first that certifies)
};

/// One grid axis: values are decimal numbers or true/false, written into the problem file at
/// `parameter` (created when the problem file does not have it; the problem reader judges it).
struct EnvelopeAxis {
  std::string parameter;
  std::vector<std::string> values;  ///< as written in the study file
};

struct EnvelopeSpec {
  std::string file;          ///< study file path
  std::string title;
  std::string problem_file;  ///< resolved path of the base problem
  std::vector<EnvelopeAxis> grid;
  EnvelopeScaleSearch disturbance;  ///< scales every entry of bounds.disturbance
  EnvelopeScaleSearch speed;        ///< scales bounds.jacobian_ranges.v_f and .v_u
  EnvelopeCellSearch cells;
  double design_time_limit = 0.0;   ///< s per design (0: none); a stopped design is not certified
  /// Resolved at load: the dotted keys the disturbance scale multiplies, and the state names
  /// (columns of the half-widths).
  std::vector<std::string> disturbance_keys;
  std::vector<std::string> state_names;
};

enum class EnvelopeSearchKind { kDisturbance, kSpeed, kCells };
/// "disturbance" | "speed" | "cells".
[[nodiscard]] std::string toString(EnvelopeSearchKind k);

/// One full design of the study.
struct EnvelopeEvaluation {
  std::size_t point = 0;     ///< grid point index
  EnvelopeSearchKind search = EnvelopeSearchKind::kDisturbance;
  double value = 0.0;        ///< the scale, or the cell count
  bool certified = false;    ///< the design's certification report: certified
  bool lmi_feasible = false; ///< LMI (9) certificate holds
  bool sets_computed = false;
  bool sets_feasible = false;  ///< the tube sets are certified (status "certified")
  double lmi_margin = 0.0;     ///< worst margin of the LMI certificate
  std::string gains;           ///< DesignResult::gains: LMI (9) or tube-aware (and whether it fell back)
  double rpi_ratio = std::numeric_limits<double>::quiet_NaN();  ///< minimal-RPI lower bound / ΔX (worst coordinate)
  std::vector<double> tube_half_width;  ///< per state, max(|lower|, |upper|) of the outer box of Z_x; empty: none
  /// The gain-independent bound when the sets ran and failed (decision 148): "ruled out" (proved:
  /// no gains, no tube), "open" (inconclusive) or "" (not run); the node and iteration of the proof.
  std::string any_gains;
  int any_gains_node = -1;
  int any_gains_iterations = 0;
  std::string weakest;       ///< the certification report's weakest link ("" when certified)
  std::string reason;        ///< why it fails: the sets' message, the LMI diagnosis or the input error
  double seconds = 0.0;      ///< wall time (envelope_timing.csv only)
};

/// Result of one search at one grid point.
struct EnvelopeSearchResult {
  EnvelopeSearchKind search = EnvelopeSearchKind::kDisturbance;
  bool found = false;      ///< some evaluated value certifies
  /// Scale search: the largest certified scale (the bracket's lower end); cells: the coarsest
  /// certified count. NaN when none.
  double certified_value = std::numeric_limits<double>::quiet_NaN();
  /// Scale search: the smallest evaluated scale above certified_value that fails (the bracket's
  /// upper end; NaN when the upper end certifies). Cells: NaN.
  double failed_value = std::numeric_limits<double>::quiet_NaN();
  int designs = 0;
  std::string reason;      ///< weakest link / reason at failed_value (scale) or at the last count (cells)
};

struct EnvelopePoint {
  std::size_t index = 0;
  std::vector<std::string> values;  ///< one per grid axis
  std::vector<EnvelopeSearchResult> searches;  ///< disturbance, speed, cells (the enabled ones, in that order)
};

struct EnvelopeResult {
  EnvelopeSpec spec;
  std::vector<EnvelopePoint> points;            ///< row-major over the grid (last axis fastest)
  std::vector<EnvelopeEvaluation> evaluations;  ///< in the order run
  double seconds = 0.0;
  /// A --time-limit (the active core::Budget) ended the study: the searches after it are
  /// incomplete (their results say so).
  std::string stopped;
};

/// True when the file is a YAML mapping with `type: envelope`.
[[nodiscard]] bool isEnvelopeStudy(const std::string& path);
/// Loads and validates; InputError names file, line, field, value and rule.
[[nodiscard]] EnvelopeSpec loadEnvelopeStudy(const std::string& path);
/// --quick (ctest): the ends of every grid axis, coarse bisections (at most 3 designs per
/// search), the first and last cell count.
void makeEnvelopeQuick(EnvelopeSpec& spec);

/// One full design of the study: grid point `point`, search `kind` at `value`.
[[nodiscard]] EnvelopeEvaluation evaluateEnvelope(const EnvelopeSpec& spec, std::size_t point, EnvelopeSearchKind kind,
                                                  double value);
/// The problem-file text of that design (what evaluateEnvelope designs), for re-running it.
[[nodiscard]] std::string envelopeProblemText(const EnvelopeSpec& spec, std::size_t point, EnvelopeSearchKind kind,
                                              double value);

/// Runs every grid point's searches. Progress: designs done, an upper bound of the total, label.
/// An active core::Budget (the CLI's --time-limit) that runs out ends the study with the
/// results so far (EnvelopeResult::stopped).
[[nodiscard]] EnvelopeResult runEnvelopeStudy(const EnvelopeSpec& spec, const StudyProgress& progress = {});

/// Writes DIR/envelope.csv (one row per design), DIR/envelope.md (the envelope per grid point and
/// every design), DIR/envelope.png with DIR/envelope.gp and DIR/envelope_plot.dat (gnuplot; when
/// it fails the png is skipped and a warning returned) and DIR/envelope_timing.csv (wall times,
/// the only file that differs between runs). Creates DIR. Returns warnings.
[[nodiscard]] std::vector<std::string> writeEnvelopeOutputs(const EnvelopeResult& result, const std::string& dir);

}  // namespace tubewalk::design
