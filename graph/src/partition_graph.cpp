#include "tubewalk/graph/partition_graph.hpp"

#include <algorithm>
#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/graphviz.hpp>
#include <boost/graph/strong_components.hpp>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <stdexcept>

#include "tubewalk/core/angles.hpp"
#include "tubewalk/core/error.hpp"

namespace tubewalk::graph {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

using BoostGraph = boost::adjacency_list<boost::setS, boost::vecS, boost::bidirectionalS>;

std::string num(double v) {
  std::ostringstream s;
  s << std::setprecision(10) << v;
  return s.str();
}

/// Touching tolerance of the edge rule: overlaps shorter than this count as "only touching".
double touchTolerance(double a, double b) { return 1e-9 * std::max({1.0, std::abs(a), std::abs(b)}); }

/// True iff the half-open cell [lo_j, hi_j) meets the reachable set [lo_i − δ, hi_i + δ) with an
/// overlap longer than the touching tolerance (decision: touching boundaries are not edges).
bool intervalsOverlap(double lo_i, double hi_i, double lo_j, double hi_j, double delta) {
  const double a = std::max(lo_i - delta, lo_j);
  const double b = std::min(hi_i + delta, hi_j);
  return b - a > touchTolerance(a, b);
}

bool cellReachable(const CoordinatePartition& c, int ci, int cj, double delta) {
  const double lo_i = c.boundaries[static_cast<std::size_t>(ci)];
  const double hi_i = c.boundaries[static_cast<std::size_t>(ci) + 1];
  const double lo_j = c.boundaries[static_cast<std::size_t>(cj)];
  const double hi_j = c.boundaries[static_cast<std::size_t>(cj) + 1];
  if (!c.wrap) return intervalsOverlap(lo_i, hi_i, lo_j, hi_j, delta);
  // S¹: a reachable interval [lo_i − δ, hi_i + δ) at least 2π long covers the circle, so every
  // cell is reachable (this also bounds the loop below for any finite δ: k_max ≤ 3).
  if (!(delta + (hi_i - lo_i) < kTwoPi)) return true;
  // Otherwise compare with every 2π-shifted copy of C_j that can meet the reachable interval.
  const int k_max = static_cast<int>(std::ceil((delta + (hi_i - lo_i)) / kTwoPi)) + 1;
  for (int k = -k_max; k <= k_max; ++k) {
    const double shift = kTwoPi * k;
    if (intervalsOverlap(lo_i, hi_i, lo_j + shift, hi_j + shift, delta)) return true;
  }
  return false;
}

/// Cell of value v in one coordinate partition, −1 when outside (non-wrapped coordinate).
int cellInCoordinate(const CoordinatePartition& c, double v) {
  if (!std::isfinite(v) || c.boundaries.size() < 2) return -1;
  const double b0 = c.boundaries.front();
  if (c.wrap) {
    v = b0 + (v - b0) - kTwoPi * std::floor((v - b0) / kTwoPi);  // into [b0, b0 + 2π)
    if (v >= b0 + kTwoPi) v -= kTwoPi;
  } else if (v < b0 || v >= c.boundaries.back()) {
    return -1;
  }
  // Half-open cells [b_c, b_{c+1}): the last boundary ≤ v.
  auto it = std::upper_bound(c.boundaries.begin(), c.boundaries.end(), v);
  int idx = static_cast<int>(it - c.boundaries.begin()) - 1;
  return std::clamp(idx, 0, c.cellCount() - 1);
}

}  // namespace

struct PartitionGraph::Impl {
  std::vector<CoordinatePartition> coords;
  std::vector<Node> nodes;
  std::map<int, std::size_t> index_of;      // id → position in nodes
  std::vector<std::vector<int>> successors;  // per position, sorted ids
  BoostGraph g;
  bool chain = false;                        // chain graph of a trajectory (no coordinates)

  void build(const std::vector<std::pair<int, int>>& edges) {
    index_of.clear();
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      if (!index_of.emplace(nodes[k].id, k).second)
        throw InputError("nodes.id", std::to_string(nodes[k].id), "duplicate node id");
    }
    g = BoostGraph(nodes.size());
    for (const auto& [a, b] : edges) {
      const auto ia = index_of.find(a);
      const auto ib = index_of.find(b);
      const std::string e = std::to_string(a) + " -> " + std::to_string(b);
      if (ia == index_of.end()) throw InputError("edges", e, "node " + std::to_string(a) + " is not in the graph");
      if (ib == index_of.end()) throw InputError("edges", e, "node " + std::to_string(b) + " is not in the graph");
      boost::add_edge(ia->second, ib->second, g);
    }
    successors.assign(nodes.size(), {});
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      auto [it, end] = boost::out_edges(k, g);
      for (; it != end; ++it) successors[k].push_back(nodes[boost::target(*it, g)].id);
      std::sort(successors[k].begin(), successors[k].end());
    }
  }

  std::size_t pos(int id) const {
    auto it = index_of.find(id);
    if (it == index_of.end()) throw std::out_of_range("PartitionGraph: node " + std::to_string(id) + " is not in the graph");
    return it->second;
  }
};

PartitionGraph::PartitionGraph() : impl_(std::make_unique<Impl>()) {}
PartitionGraph::~PartitionGraph() = default;
PartitionGraph::PartitionGraph(const PartitionGraph& o) : impl_(std::make_unique<Impl>(*o.impl_)) {}
PartitionGraph& PartitionGraph::operator=(const PartitionGraph& o) {
  if (this != &o) impl_ = std::make_unique<Impl>(*o.impl_);
  return *this;
}
PartitionGraph::PartitionGraph(PartitionGraph&& o) noexcept : impl_(std::move(o.impl_)) {
  o.impl_ = nullptr;
}
PartitionGraph& PartitionGraph::operator=(PartitionGraph&& o) noexcept {
  impl_ = std::move(o.impl_);
  return *this;
}

PartitionGraph::PartitionGraph(std::vector<CoordinatePartition> coords, std::vector<Node> nodes,
                               const std::vector<std::pair<int, int>>& edges)
    : impl_(std::make_unique<Impl>()) {
  for (std::size_t c = 0; c < coords.size(); ++c) {
    const auto& b = coords[c].boundaries;
    const std::string field = "partition[" + std::to_string(c) + "].boundaries";
    if (b.size() < 2) throw InputError(field, std::to_string(b.size()) + " values", "needs at least 2 boundaries");
    for (std::size_t k = 0; k + 1 < b.size(); ++k)
      if (!(b[k] < b[k + 1]) || !std::isfinite(b[k]) || !std::isfinite(b[k + 1]))
        throw InputError(field, num(b[k + 1]), "boundaries must be finite and strictly increasing");
    if (coords[c].wrap && std::abs(b.back() - b.front() - kTwoPi) > 1e-6)
      throw InputError(field, num(b.back() - b.front()), "a wrapped (S1) partition must span exactly 2*pi");
  }
  impl_->coords = std::move(coords);
  impl_->nodes = std::move(nodes);
  std::sort(impl_->nodes.begin(), impl_->nodes.end(), [](const Node& a, const Node& b) { return a.id < b.id; });
  impl_->build(edges);
}

std::vector<std::pair<int, int>> PartitionGraph::edgesFromRateBound(const std::vector<CoordinatePartition>& coords,
                                                                    const std::vector<Node>& nodes,
                                                                    const std::vector<double>& rate_bound,
                                                                    double sample_time) {
  if (rate_bound.size() != coords.size())
    throw InputError("partition.edges.rate_bound", std::to_string(rate_bound.size()) + " values",
                     "needs one rate bound per scheduling coordinate (" + std::to_string(coords.size()) + ")");
  for (double r : rate_bound)
    if (!(r >= 0.0) || !std::isfinite(r)) throw InputError("partition.edges.rate_bound", num(r), "must be a finite number >= 0");
  if (!(sample_time > 0.0) || !std::isfinite(sample_time))
    throw InputError("sample_time", num(sample_time), "must be a finite number > 0");
  for (const Node& a : nodes) {
    if (a.cell_index.size() != coords.size())
      throw InputError("nodes.cell_index", "node " + std::to_string(a.id),
                       "needs one cell index per scheduling coordinate (" + std::to_string(coords.size()) + ")");
    for (std::size_t c = 0; c < coords.size(); ++c)
      if (a.cell_index[c] < 0 || a.cell_index[c] >= coords[c].cellCount() || coords[c].boundaries.size() < 2)
        throw InputError("nodes.cell_index", "node " + std::to_string(a.id) + ": " + std::to_string(a.cell_index[c]),
                         "must be a cell of coordinate " + std::to_string(c));
  }
  std::vector<std::pair<int, int>> edges;
  for (const Node& a : nodes) {
    for (const Node& b : nodes) {
      bool reach = true;
      if (a.id != b.id) {
        for (std::size_t c = 0; c < coords.size() && reach; ++c) {
          reach = cellReachable(coords[c], a.cell_index[c], b.cell_index[c], rate_bound[c] * sample_time);
        }
      }
      if (reach) edges.emplace_back(a.id, b.id);
    }
  }
  std::sort(edges.begin(), edges.end());
  return edges;
}

PartitionGraph PartitionGraph::chain(const std::vector<VectorXd>& x_ref, const std::vector<VectorXd>& u_ref,
                                     const Node& prototype) {
  if (x_ref.empty()) throw InputError("chain.x_ref", "0 samples", "a chain graph needs at least one sample");
  if (u_ref.size() != x_ref.size())
    throw InputError("chain.u_ref", std::to_string(u_ref.size()) + " samples",
                     "must have as many samples as x_ref (" + std::to_string(x_ref.size()) + ")");
  const Index n = prototype.x_center.size();
  const Index m = prototype.u_center.size();
  std::vector<Node> nodes;
  std::vector<std::pair<int, int>> edges;
  const int last = static_cast<int>(x_ref.size()) - 1;
  for (int k = 0; k <= last; ++k) {
    const auto& x = x_ref[static_cast<std::size_t>(k)];
    const auto& u = u_ref[static_cast<std::size_t>(k)];
    if (x.size() != n || u.size() != m)
      throw InputError("chain.sample", std::to_string(k), "x_ref/u_ref size differs from the prototype node");
    Node nd = prototype;
    nd.id = k;
    nd.cell_index = {k};
    nd.x_center = x;
    nd.u_center = u;
    if (prototype.region.dim() == n) {
      const VectorXd s = x - prototype.x_center;
      nd.region = core::Box(prototype.region.lower + s, prototype.region.upper + s);
    }
    if (prototype.input_region.dim() == m) {
      const VectorXd s = u - prototype.u_center;
      nd.input_region = core::Box(prototype.input_region.lower + s, prototype.input_region.upper + s);
    }
    nd.cell = core::Box();
    nd.theta = VectorXd();
    nodes.push_back(std::move(nd));
    edges.emplace_back(k, k);
    if (k < last) edges.emplace_back(k, k + 1);
  }
  PartitionGraph g({}, std::move(nodes), edges);
  g.impl_->chain = true;
  return g;
}

int PartitionGraph::size() const { return static_cast<int>(impl_->nodes.size()); }
const std::vector<Node>& PartitionGraph::nodes() const { return impl_->nodes; }
const Node& PartitionGraph::node(int id) const { return impl_->nodes[impl_->pos(id)]; }
bool PartitionGraph::hasNode(int id) const { return impl_->index_of.count(id) > 0; }

std::vector<int> PartitionGraph::ids() const {
  std::vector<int> v;
  v.reserve(impl_->nodes.size());
  for (const auto& n : impl_->nodes) v.push_back(n.id);
  return v;
}

const std::vector<int>& PartitionGraph::successors(int id) const { return impl_->successors[impl_->pos(id)]; }

std::vector<int> PartitionGraph::predecessors(int id) const {
  const std::size_t p = impl_->pos(id);
  std::vector<int> v;
  auto [it, end] = boost::in_edges(p, impl_->g);
  for (; it != end; ++it) v.push_back(impl_->nodes[boost::source(*it, impl_->g)].id);
  std::sort(v.begin(), v.end());
  return v;
}

bool PartitionGraph::hasEdge(int from, int to) const {
  if (!hasNode(from) || !hasNode(to)) return false;
  const auto& s = successors(from);
  return std::binary_search(s.begin(), s.end(), to);
}

std::vector<std::pair<int, int>> PartitionGraph::edges() const {
  std::vector<std::pair<int, int>> e;
  for (std::size_t k = 0; k < impl_->nodes.size(); ++k)
    for (int t : impl_->successors[k]) e.emplace_back(impl_->nodes[k].id, t);
  std::sort(e.begin(), e.end());
  return e;
}

int PartitionGraph::edgeCount() const { return static_cast<int>(boost::num_edges(impl_->g)); }

const std::vector<CoordinatePartition>& PartitionGraph::coordinates() const { return impl_->coords; }

std::vector<int> PartitionGraph::schedulingStates() const {
  std::vector<int> v;
  for (const auto& c : impl_->coords) v.push_back(c.state);
  return v;
}

std::vector<std::vector<int>> PartitionGraph::stronglyConnectedComponents() const {
  const std::size_t nv = impl_->nodes.size();
  std::vector<int> comp(nv, 0);
  const int count = nv == 0 ? 0
                            : boost::strong_components(
                                  impl_->g, boost::make_iterator_property_map(comp.begin(), boost::get(boost::vertex_index, impl_->g)));
  std::vector<std::vector<int>> out(static_cast<std::size_t>(count));
  for (std::size_t k = 0; k < nv; ++k) out[static_cast<std::size_t>(comp[k])].push_back(impl_->nodes[k].id);
  for (auto& c : out) std::sort(c.begin(), c.end());
  std::sort(out.begin(), out.end());
  return out;
}

int PartitionGraph::cellOf(const VectorXd& x) const {
  const auto& cs = impl_->coords;
  if (cs.empty()) return -1;
  int id = 0;
  int stride = 1;
  for (const auto& c : cs) {
    if (c.state < 0 || c.state >= x.size()) return -1;
    const int ci = cellInCoordinate(c, x[c.state]);
    if (ci < 0) return -1;
    id += ci * stride;
    stride *= c.cellCount();
  }
  return id;
}

std::optional<int> PartitionGraph::nodeOf(const VectorXd& x) const {
  const int c = cellOf(x);
  if (c < 0 || !hasNode(c)) return std::nullopt;
  return c;
}

std::vector<int> PartitionGraph::walkFromTrajectory(const std::vector<VectorXd>& xs, WalkCheck* check) const {
  std::vector<int> walk;
  WalkCheck result;
  const int last = size() - 1;
  for (std::size_t k = 0; k < xs.size(); ++k) {
    int id = -1;
    if (impl_->chain) {
      id = std::min(static_cast<int>(k), last);  // chain graph: node = sample index, held at the end
    } else {
      const int cell = cellOf(xs[k]);
      if (cell < 0 || !hasNode(cell)) {
        std::ostringstream s;
        s << "sample " << k << ": ";
        bool first = true;
        for (const auto& c : impl_->coords) {
          s << (first ? "" : ", ") << "x[" << c.state << "] = "
            << (c.state < xs[k].size() ? num(xs[k][c.state]) : std::string("(missing)"));
          first = false;
        }
        if (cell < 0)
          s << " is outside the partition";
        else
          s << " is in cell " << cell << ", which is not a node of the graph";
        result.valid = false;
        result.sample = static_cast<int>(k);
        result.pair = {walk.empty() ? -1 : walk.back(), -1};
        result.message = s.str();
        break;
      }
      id = cell;
    }
    if (!walk.empty() && !hasEdge(walk.back(), id)) {
      result.valid = false;
      result.sample = static_cast<int>(k);
      result.pair = {walk.back(), id};
      result.message = "sample " + std::to_string(k) + ": edge " + std::to_string(walk.back()) + " -> " +
                       std::to_string(id) + " is not in the graph";
      break;
    }
    walk.push_back(id);
  }
  if (check != nullptr) *check = result;
  return walk;
}

WalkCheck PartitionGraph::validateWalk(const std::vector<int>& walk) const {
  WalkCheck r;
  for (std::size_t k = 0; k < walk.size(); ++k) {
    const int prev = k == 0 ? -1 : walk[k - 1];
    if (!hasNode(walk[k])) {
      r.valid = false;
      r.sample = static_cast<int>(k);
      r.pair = {prev, walk[k]};
      r.message = "sample " + std::to_string(k) + ": node " + std::to_string(walk[k]) + " is not in the graph";
      return r;
    }
    if (k > 0 && !hasEdge(prev, walk[k])) {
      r.valid = false;
      r.sample = static_cast<int>(k);
      r.pair = {prev, walk[k]};
      r.message = "sample " + std::to_string(k) + ": edge " + std::to_string(prev) + " -> " +
                  std::to_string(walk[k]) + " is not in the graph";
      return r;
    }
  }
  return r;
}

PartitionGraph PartitionGraph::subgraph(const std::vector<int>& ids) const {
  std::set<int> keep;
  std::vector<Node> nodes;
  for (int id : ids) {
    if (!hasNode(id)) throw InputError("subgraph", std::to_string(id), "is not a node of the graph");
    if (!keep.insert(id).second) throw InputError("subgraph", std::to_string(id), "duplicate node id");
    nodes.push_back(node(id));
  }
  std::vector<std::pair<int, int>> edges;
  for (const auto& [a, b] : this->edges())
    if (keep.count(a) && keep.count(b)) edges.emplace_back(a, b);
  PartitionGraph g(impl_->coords, std::move(nodes), edges);
  g.impl_->chain = impl_->chain;
  return g;
}

std::string PartitionGraph::toDot() const {
  const auto& nodes = impl_->nodes;
  auto vertex_writer = [&nodes](std::ostream& out, std::size_t v) {
    const Node& n = nodes[v];
    std::ostringstream label;
    label << n.id;
    if (n.theta.size() > 0) {
      label << "\\nTheta=";
      for (Index k = 0; k < n.theta.size(); ++k) label << (k ? "," : "") << std::setprecision(4) << n.theta[k];
    }
    out << "[label=\"" << label.str() << "\"]";
  };
  auto graph_writer = [](std::ostream& out) { out << "rankdir=LR;\n"; };
  std::vector<int> dot_ids = ids();  // DOT names are node ids, not vertex positions
  std::ostringstream s;
  boost::write_graphviz(s, impl_->g, vertex_writer, boost::default_writer(), graph_writer,
                        boost::make_iterator_property_map(dot_ids.begin(), boost::get(boost::vertex_index, impl_->g)));
  return s.str();
}

}  // namespace tubewalk::graph
