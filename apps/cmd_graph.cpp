// `tubewalk graph PROBLEM.yaml [--dot FILE] [--json]`: the partition graph of a problem file.
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "commands.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/graph/problem.hpp"

namespace tubewalk::apps {
namespace {

struct GraphOptions {
  std::string problem;
  std::string dot;
  bool json = false;
};

std::string fmt(double v, int prec = 4) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", prec, v);
  return buf;
}

std::string ids(const std::vector<int>& v) {
  std::string s = "{";
  for (std::size_t k = 0; k < v.size(); ++k) s += (k ? ", " : "") + std::to_string(v[k]);
  return s + "}";
}

nlohmann::json vec(const VectorXd& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Index k = 0; k < v.size(); ++k) a.push_back(v[k]);
  return a;
}

nlohmann::json box(const core::Box& b) { return {{"lower", vec(b.lower)}, {"upper", vec(b.upper)}}; }

nlohmann::json matrix(const MatrixXd& M) {
  nlohmann::json a = nlohmann::json::array();
  for (Index r = 0; r < M.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (Index c = 0; c < M.cols(); ++c) row.push_back(M(r, c));
    a.push_back(row);
  }
  return a;
}

void runGraph(const GraphOptions& o, CommandContext& ctx) {
  const graph::Problem pr = graph::loadProblem(o.problem);
  const graph::PartitionGraph& g = pr.graph;
  const auto snames = pr.model->stateNames();
  const auto inames = pr.model->inputNames();
  const auto sched = g.schedulingStates();
  const auto sccs = g.stronglyConnectedComponents();
  int self_loops = 0;
  for (int id : g.ids()) self_loops += g.hasEdge(id, id) ? 1 : 0;

  if (!o.dot.empty()) {
    std::ofstream out(o.dot);
    if (!out) throw InputError("--dot", o.dot, "cannot be written");
    out << g.toDot();
    if (!out) throw InputError("--dot", o.dot, "write failed");
  }

  if (o.json) {
    nlohmann::json j;
    j["problem"] = pr.file;
    j["name"] = pr.name;
    j["problem_hash"] = pr.hash;
    j["model"] = pr.model->name();
    j["sample_time"] = pr.discretization.sample_time;
    j["discretization"] = {{"method", core::toString(pr.discretization.method)},
                           {"substeps", pr.discretization.substeps}};
    j["states"] = snames;
    j["inputs"] = inames;
    nlohmann::json coords = nlohmann::json::array();
    for (const auto& c : g.coordinates())
      coords.push_back({{"state", snames[static_cast<std::size_t>(c.state)]},
                        {"wrap", c.wrap},
                        {"cells", c.cellCount()},
                        {"boundaries", c.boundaries},
                        {"centers", c.centers}});
    j["partition"] = coords;
    j["node_count"] = g.size();
    j["edge_count"] = g.edgeCount();
    nlohmann::json nodes = nlohmann::json::array();
    for (const auto& n : g.nodes()) {
      nodes.push_back({{"id", n.id},
                       {"theta", vec(n.theta)},
                       {"cell", box(n.cell)},
                       {"x_center", vec(n.x_center)},
                       {"u_center", vec(n.u_center)},
                       {"region", box(n.region)},
                       {"input_region", box(n.input_region)},
                       {"L", matrix(n.L)},
                       {"R", matrix(n.R)},
                       {"successors", g.successors(n.id)},
                       {"predecessors", g.predecessors(n.id)},
                       {"self_loop", g.hasEdge(n.id, n.id)}});
    }
    j["nodes"] = nodes;
    nlohmann::json edges = nlohmann::json::array();
    for (const auto& [a, b] : g.edges()) edges.push_back({a, b});
    j["edges"] = edges;
    j["self_loop_count"] = self_loops;
    j["strongly_connected_components"] = sccs;
    std::cout << j.dump(2) << "\n";
    ctx.exit_code = kExitOk;
    return;
  }

  std::ostringstream s;
  s << "problem  " << pr.name << " (" << pr.file << ")\n";
  s << "model    " << pr.model->name() << ", T_s = " << pr.discretization.sample_time << " s, "
    << core::toString(pr.discretization.method) << " x" << pr.discretization.substeps << "\n";
  for (const auto& c : g.coordinates())
    s << "partition " << snames[static_cast<std::size_t>(c.state)] << ": " << c.cellCount() << " cells"
      << (c.wrap ? " on S1" : "") << ", " << g.size() << " used\n";
  s << "\nnodes: " << g.size() << "\n";
  s << "  id      Theta  cell                    out  in  successors\n";
  for (const auto& n : g.nodes()) {
    std::string th, cell;
    for (Index k = 0; k < n.theta.size(); ++k) th += (k ? "," : "") + fmt(n.theta[k]);
    for (Index k = 0; k < n.cell.dim(); ++k)
      cell += (k ? " x " : "") + std::string("[") + fmt(n.cell.lower[k]) + ", " + fmt(n.cell.upper[k]) + ")";
    char line[256];
    std::snprintf(line, sizeof(line), "  %2d  %9s  %-22s  %3zu %3zu  ", n.id, th.c_str(), cell.c_str(),
                  g.successors(n.id).size(), g.predecessors(n.id).size());
    s << line << ids(g.successors(n.id)) << "\n";
  }
  s << "\nregions (state box over which each node's Jacobians are bounded):\n";
  for (const auto& n : g.nodes()) {
    s << "  " << n.id << ":";
    for (Index k = 0; k < n.region.dim(); ++k)
      s << " " << snames[static_cast<std::size_t>(k)] << " [" << fmt(n.region.lower[k], 3) << ", "
        << fmt(n.region.upper[k], 3) << "]";
    s << " | u_center";
    for (Index k = 0; k < n.u_center.size(); ++k) s << " " << inames[static_cast<std::size_t>(k)] << "=" << fmt(n.u_center[k]);
    s << "\n";
  }
  s << "\nedges: " << g.edgeCount() << "\n ";
  for (const auto& [a, b] : g.edges()) s << " " << a << "->" << b;
  s << "\n\nwalk facts:\n";
  s << "  self-loops: " << self_loops << " of " << g.size() << " nodes (a walk can stay in a node"
    << (self_loops == g.size() ? ")" : " only where it has one)") << "\n";
  s << "  strongly connected components: " << sccs.size();
  for (const auto& c : sccs) s << " " << ids(c);
  s << (sccs.size() == 1 ? " (every node reaches every node)" : "") << "\n";
  std::vector<int> sinks;
  for (int id : g.ids()) {
    const auto& succ = g.successors(id);
    if (std::all_of(succ.begin(), succ.end(), [id](int t) { return t == id; })) sinks.push_back(id);
  }
  if (!sinks.empty()) s << "  nodes a walk cannot leave: " << ids(sinks) << "\n";
  if (!o.dot.empty()) s << "  DOT written to " << o.dot << "\n";
  std::cout << s.str();
  ctx.exit_code = kExitOk;
}

}  // namespace

void registerGraphCommand(CLI::App& app, CommandContext& ctx) {
  auto opts = std::make_shared<GraphOptions>();
  CLI::App* sub = app.add_subcommand("graph", "Load a problem file and print its partition graph");
  sub->add_option("problem", opts->problem, "problem file (YAML, docs/problem-format.md)")->required();
  sub->add_option("--dot", opts->dot, "also write the graph as Graphviz DOT to FILE");
  sub->add_flag("--json", opts->json, "machine-readable output (nodes, edges, counts)");
  sub->callback([opts, &ctx]() { runGraph(*opts, ctx); });
}

}  // namespace tubewalk::apps
