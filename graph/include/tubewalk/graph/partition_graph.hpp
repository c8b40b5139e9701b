#pragma once
/// @file partition_graph.hpp
/// The partition graph (SPEC §2): cells of the scheduling coordinates, one node per used cell,
/// out-neighbour edges N⁺(i) (self-loops included). Boost Graph lives in the .cpp only.
///
/// Node ids are cell indices of the full partition: a forward-flight problem that uses cells
/// {7, 0, 1} of the 8-cell ring has nodes with ids 7, 0 and 1.
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tubewalk/core/sets.hpp"
#include "tubewalk/core/types.hpp"

namespace tubewalk::graph {

/// Partition of one scheduling coordinate into consecutive cells [b_c, b_{c+1}).
/// With wrap (S¹) the coordinate is an angle; boundaries span exactly 2π and the last cell's
/// upper end is the first boundary + 2π.
struct CoordinatePartition {
  int state = 0;                   ///< index of the scheduled state coordinate
  bool wrap = false;               ///< S¹ coordinate
  std::vector<double> boundaries;  ///< strictly increasing; cells = boundaries.size() − 1
  std::vector<double> centers;     ///< Θ per cell (default: midpoints)
  [[nodiscard]] int cellCount() const { return static_cast<int>(boundaries.size()) - 1; }
};

/// Everything a node carries before design.
struct Node {
  int id = 0;
  std::vector<int> cell_index;  ///< per scheduling coordinate
  core::Box cell;               ///< the cell in scheduling coordinates
  VectorXd theta;               ///< Θ_i (scheduling coordinates of the centre)
  VectorXd x_center;            ///< linearisation centre x̄_i (n)
  VectorXd u_center;            ///< ū_i (m)
  core::Box region;             ///< state box over which Jacobians are bounded (n)
  core::Box input_region;       ///< input box over which Jacobians are bounded (m)
  MatrixXd L;                   ///< stage weight (n×n)
  MatrixXd R;                   ///< stage weight (m×m)
};

/// Result of mapping or validating a walk. ok() or the first failure, named.
struct WalkCheck {
  bool valid = true;
  int sample = -1;               ///< first offending sample index (the later of the pair)
  std::pair<int, int> pair{-1, -1};  ///< offending (from, to) node ids; to = −1 if outside
  std::string message;           ///< "sample 17: edge 0 -> 2 is not in the graph"
  [[nodiscard]] bool ok() const { return valid; }
};

class PartitionGraph {
 public:
  PartitionGraph();
  ~PartitionGraph();
  PartitionGraph(const PartitionGraph&);
  PartitionGraph& operator=(const PartitionGraph&);
  PartitionGraph(PartitionGraph&&) noexcept;
  PartitionGraph& operator=(PartitionGraph&&) noexcept;

  /// Graph over `nodes` with the given directed edges (ids). Throws InputError on unknown ids.
  PartitionGraph(std::vector<CoordinatePartition> coords, std::vector<Node> nodes,
                 const std::vector<std::pair<int, int>>& edges);

  /// Edges from a rate bound (SPEC §2): (i, j) iff C_j ∩ (C_i ⊕ [−r T_s, r T_s]) ≠ ∅ per
  /// scheduling coordinate (with wrap), r = rate_bound[c]. Self-loops always.
  [[nodiscard]] static std::vector<std::pair<int, int>> edgesFromRateBound(
      const std::vector<CoordinatePartition>& coords, const std::vector<Node>& nodes,
      const std::vector<double>& rate_bound, double sample_time);

  /// Chain graph of a known trajectory with N + 1 samples: N⁺(k) = {k, min(k+1, N)}. Node k
  /// gets centre x_ref(k), u_ref(k); regions and weights are copied from `prototype`
  /// (region/input_region re-centred on each sample).
  [[nodiscard]] static PartitionGraph chain(const std::vector<VectorXd>& x_ref, const std::vector<VectorXd>& u_ref,
                                            const Node& prototype);

  [[nodiscard]] int size() const;
  [[nodiscard]] const std::vector<Node>& nodes() const;
  [[nodiscard]] const Node& node(int id) const;  ///< throws std::out_of_range
  [[nodiscard]] bool hasNode(int id) const;
  [[nodiscard]] std::vector<int> ids() const;
  [[nodiscard]] const std::vector<int>& successors(int id) const;  ///< sorted
  [[nodiscard]] std::vector<int> predecessors(int id) const;
  [[nodiscard]] bool hasEdge(int from, int to) const;
  [[nodiscard]] std::vector<std::pair<int, int>> edges() const;  ///< sorted
  [[nodiscard]] int edgeCount() const;
  [[nodiscard]] const std::vector<CoordinatePartition>& coordinates() const;
  [[nodiscard]] std::vector<int> schedulingStates() const;

  /// Strongly connected components (ids), for "which walks can repeat" facts.
  [[nodiscard]] std::vector<std::vector<int>> stronglyConnectedComponents() const;

  /// Node whose cell contains the scheduling coordinates of x (nearest Θ with wrap, among the
  /// cells of the full partition); nullopt when that cell is not a node of this graph.
  [[nodiscard]] std::optional<int> nodeOf(const VectorXd& x) const;
  /// Cell index of the full partition for x (the same rule, ignoring which cells are nodes).
  [[nodiscard]] int cellOf(const VectorXd& x) const;

  /// Walk of a sampled trajectory (one node per sample). On failure `check` names the sample and
  /// the pair and the returned walk holds the samples mapped so far.
  [[nodiscard]] std::vector<int> walkFromTrajectory(const std::vector<VectorXd>& xs, WalkCheck* check) const;
  /// Valid iff every node exists and every consecutive pair is an edge.
  [[nodiscard]] WalkCheck validateWalk(const std::vector<int>& walk) const;

  /// Subgraph on `ids` keeping the edges among them.
  [[nodiscard]] PartitionGraph subgraph(const std::vector<int>& ids) const;

  /// Graphviz DOT text (nodes labelled with id and Θ).
  [[nodiscard]] std::string toDot() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tubewalk::graph
