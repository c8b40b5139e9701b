// Downstream use of the installed package: load a problem, check the hover equilibrium of the
// discrete model and a walk, print the graph size.
#include <cmath>
#include <iostream>
#include <vector>

#include "tubewalk/core/discretization.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/graph/problem.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: tubewalk_consumer PROBLEM.yaml\n";
    return 2;
  }
  try {
    const tubewalk::graph::Problem p = tubewalk::graph::loadProblem(argv[1]);
    const tubewalk::core::DiscreteModel f(p.model, p.discretization);
    const auto& n0 = p.graph.node(p.graph.ids().front());
    const Eigen::VectorXd x = Eigen::VectorXd::Zero(f.stateDim());
    const Eigen::VectorXd next = f.step(x, n0.u_center);
    if ((next - x).norm() > 1e-12) {
      std::cerr << "hover is not an equilibrium\n";
      return 1;
    }
    std::vector<int> walk{p.graph.ids().front()};
    for (int k = 0; k < 4; ++k) walk.push_back(p.graph.successors(walk.back()).back());
    const auto check = p.graph.validateWalk(walk);
    std::cout << "problem " << p.name << " nodes " << p.graph.size() << " edges " << p.graph.edgeCount()
              << " walk " << (check.ok() ? "valid" : check.message) << "\n";
    return 0;
  } catch (const tubewalk::InputError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
}
