// The 8-cell ring of the paper is infeasible; the diagnosis names the cells containing ±π/2.
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>

#include "tubewalk/design/design.hpp"
#include "tubewalk/graph/problem.hpp"

namespace tubewalk::design {
namespace {

TEST(DesignProblem, RingIsInfeasibleAndDiagnosisNamesCells2And6) {
  const auto problem = graph::loadProblem(std::string(TUBEWALK_SOURCE_DIR) + "/examples/problems/crazyflie_8cells.yaml");
  DesignRunOptions o;
  o.compute_sets = false;
  o.sample_check = 1000;
  const auto r = designProblem(problem, o);
  EXPECT_FALSE(r.certified());
  std::cout << summarizeDesign(r) << "design " << r.seconds << " s\n";
  const auto& bad = r.artifact.infeasible_nodes;
  EXPECT_NE(std::find(bad.begin(), bad.end(), 2), bad.end()) << summarizeDesign(r);
  EXPECT_NE(std::find(bad.begin(), bad.end(), 6), bad.end()) << summarizeDesign(r);
  EXPECT_FALSE(r.artifact.diagnosis.empty());
  // Forward-flight cells are feasible alone.
  for (int id : {7, 0, 1}) EXPECT_EQ(std::find(bad.begin(), bad.end(), id), bad.end()) << id;
}

}  // namespace
}  // namespace tubewalk::design
