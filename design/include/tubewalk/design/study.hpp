#pragma once
/// @file study.hpp
/// Feasibility studies (SPEC §4): a grid over problem-file values (partition size, error bounds,
/// input bounds, weights, rate bound — any numeric key of the problem file, by dotted path) and,
/// per grid point, bisection for the largest certified scale of chosen bounds. Every point is a
/// full design (Jacobian polytopes, LMI (9), certificate) without tube sets.
///
/// Study file (YAML; docs/design-format.md, section "Study files"):
///   title: pitch cells vs pitch-error bound
///   problem: ../problems/forward_sector.yaml      # relative to the study file
///   grid:
///     - {parameter: partition.cells, values: [1, 2, 3, 4]}
///     - {parameter: bounds.state_error.theta, values: [0.05, 0.1, 0.2]}
///   bisection:                                    # optional
///     parameters: [bounds.jacobian_ranges.v_f, bounds.jacobian_ranges.v_u]
///     lower: 0.0
///     upper: 10.0
///     tolerance: 0.05
///   sample_check: 0                               # Jacobian samples per node (default 0)
///   common_q: false
#include <functional>
#include <string>
#include <vector>

namespace tubewalk::design {

struct StudyAxis {
  std::string parameter;       ///< dotted path in the problem file, e.g. bounds.state_error.theta
  std::vector<double> values;  ///< not empty
};

struct StudyBisection {
  std::vector<std::string> parameters;  ///< scaled together: value × s (intervals: both ends)
  double lower = 0.0;                   ///< s range, 0 ≤ lower < upper
  double upper = 1.0;
  double tolerance = 0.01;              ///< stop when the bracket is narrower, > 0
};

struct StudySpec {
  std::string file;          ///< study file path
  std::string title;
  std::string problem_file;  ///< resolved path of the base problem
  std::vector<StudyAxis> grid;
  bool has_bisection = false;
  StudyBisection bisection;
  int sample_check = 0;
  bool common_q = false;
};

/// Loads and validates a study file; InputError names file, line, field, value and rule.
[[nodiscard]] StudySpec loadStudy(const std::string& path);

struct StudyPoint {
  std::size_t index = 0;          ///< position in the full grid (row-major, last axis fastest)
  std::vector<double> values;     ///< one per grid axis
  bool feasible = false;          ///< at the base values (scale 1) when there is no bisection,
                                  ///< else at the certified scale
  double scale = 0.0;             ///< largest certified scale (NaN: none in [lower, upper])
  double worst_margin = 0.0;      ///< of the reported design
  double objective = 0.0;
  int nodes = 0;
  int lmi_blocks = 0;
  int designs = 0;                ///< designs run for this point
  double seconds = 0.0;
  std::vector<int> infeasible_nodes;  ///< of the design at the base values (diagnosis), if run
  std::string error;              ///< an InputError for this point (e.g. `use` out of range)
};

/// A deterministic part of a study: point p belongs to shard `index` iff p mod count == index.
struct StudyShard {
  int index = 0;  ///< 0 ≤ index < count
  int count = 1;  ///< ≥ 1
  /// Parses "i/n" (0 ≤ i < n); throws InputError on the field `field`.
  [[nodiscard]] static StudyShard parse(const std::string& text, const std::string& field = "--shard");
};

struct StudyResult {
  StudySpec spec;
  std::vector<StudyPoint> points;  ///< row-major over the grid (last axis fastest); a shard: its points only
  StudyShard shard;                ///< which part of the grid `points` covers
  std::size_t grid_points = 0;     ///< points of the whole grid
  double seconds = 0.0;
};

/// Progress: designs done, designs expected (an upper bound), label of the current point.
using StudyProgress = std::function<void(int done, int total, const std::string& label)>;

/// Runs the points of `shard` (all points by default), in grid order.
[[nodiscard]] StudyResult runStudy(const StudySpec& spec, const StudyProgress& progress = {},
                                   const StudyShard& shard = {});

/// Writes DIR/study.csv, DIR/study.md and DIR/study.png (gnuplot pngcairo; when gnuplot is
/// missing or fails the png is skipped and the reason returned), DIR/study.gp and
/// DIR/study_plot.dat, and the wall times in DIR/study_timing.csv. Everything but the timing
/// file depends on the results only (no times, no absolute output paths), so a merged sharded
/// study writes the same bytes as one run. Creates DIR. Returns warnings. `result` must hold
/// the whole grid.
[[nodiscard]] std::vector<std::string> writeStudyOutputs(const StudyResult& result, const std::string& dir);

/// Writes DIR/study_shard.json: the effective study (spec), the shard, its points (doubles
/// exact) and times. Creates DIR.
void writeStudyShard(const StudyResult& result, const std::string& dir);

/// Reads DIR/study_shard.json of every directory and joins them into the whole study. Throws
/// InputError when the shards belong to different studies, a shard is missing or repeated, or a
/// file cannot be read.
[[nodiscard]] StudyResult mergeStudyShards(const std::vector<std::string>& dirs);

}  // namespace tubewalk::design
