// libFuzzer target: the partition-graph builder fed raw numbers (boundaries, wrap, rate bound,
// sample time, explicit edges) as the loaders would after their own checks, plus walks on it.
#include <cmath>
#include <cstring>
#include <vector>

#include "fuzz_common.hpp"
#include "tubewalk/graph/partition_graph.hpp"

namespace {

struct Bytes {
  const std::uint8_t* p;
  std::size_t n;
  double real() {
    double v = 0.0;
    if (n >= sizeof v) {
      std::memcpy(&v, p, sizeof v);
      p += sizeof v;
      n -= sizeof v;
    }
    return v;
  }
  unsigned byte() {
    if (n == 0) return 0;
    --n;
    return *p++;
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tubewalk;
  return fuzz::runOne(data, size, [&](const std::string&) {
    Bytes b{data, size};
    graph::CoordinatePartition c;
    c.state = 0;
    c.wrap = b.byte() & 1;
    const unsigned cells = 1 + b.byte() % 16;
    double v = b.real();
    if (!std::isfinite(v)) v = 0.0;
    for (unsigned i = 0; i <= cells; ++i) {
      c.boundaries.push_back(v);
      const double w = b.real();
      v += std::isfinite(w) ? std::abs(w) : 1.0;
    }
    if (c.wrap) {  // the loaders give a wrapped partition a 2π span
      const double lo = c.boundaries.front(), span = c.boundaries.back() - lo;
      if (std::isfinite(span) && span > 0)
        for (auto& x : c.boundaries) x = lo + (x - lo) * (2.0 * M_PI / span);
    }
    for (unsigned i = 0; i < cells; ++i) c.centers.push_back(0.5 * c.boundaries[i] + 0.5 * c.boundaries[i + 1]);
    std::vector<graph::Node> nodes;
    for (unsigned i = 0; i < cells; ++i) {
      graph::Node nd;
      nd.id = static_cast<int>(i);
      nd.cell_index = {static_cast<int>(i)};
      nd.cell = core::Box(Eigen::VectorXd::Constant(1, c.boundaries[i]), Eigen::VectorXd::Constant(1, c.boundaries[i + 1]));
      nd.theta = Eigen::VectorXd::Constant(1, c.centers[i]);
      nodes.push_back(nd);
    }
    std::vector<graph::CoordinatePartition> coords{c};
    std::vector<std::pair<int, int>> edges;
    if (b.byte() & 1) {
      const double rate = b.real();
      const double ts = b.real();
      edges = graph::PartitionGraph::edgesFromRateBound(coords, nodes, {rate}, ts);
    } else {
      for (unsigned k = b.byte() % 32; k > 0; --k) {
        const int from = static_cast<int>(b.byte() % (cells + 1));
        const int to = static_cast<int>(b.byte() % (cells + 1));
        edges.emplace_back(from, to);
      }
    }
    const graph::PartitionGraph g(coords, std::move(nodes), edges);
    std::vector<Eigen::VectorXd> traj;
    for (unsigned k = b.byte() % 16; k > 0; --k) traj.push_back(Eigen::VectorXd::Constant(1, b.real()));
    graph::WalkCheck check;
    const auto walk = g.walkFromTrajectory(traj, &check);
    (void)g.validateWalk(walk);
    (void)g.stronglyConnectedComponents();
  });
}
