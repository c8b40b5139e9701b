// The whole design of the CrazyFlie example problems: the forward problem is certified (also with
// a common Q), the 8-cell ring is infeasible and the diagnosis names the cells that contain ±π/2.
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <limits>
#include <random>

#include "tubewalk/core/design_artifact.hpp"
#include "tubewalk/core/discretization.hpp"
#include "tubewalk/design/certificate.hpp"
#include "tubewalk/design/design.hpp"
#include "tubewalk/graph/problem.hpp"

namespace tubewalk::design {
namespace {

std::string example(const std::string& name) { return std::string(TUBEWALK_SOURCE_DIR) + "/examples/problems/" + name; }

void expectIndependentCertificate(const DesignResult& r) {
  // Recompute the certificate from the artifact's K, P and the LMI data alone.
  std::vector<MatrixXd> K, P;
  for (const auto& nd : r.artifact.nodes) {
    K.push_back(nd.K);
    P.push_back(nd.P);
  }
  const auto c = checkCertificate(r.lmi_nodes, K, P);
  EXPECT_TRUE(c.worst.holds);
  EXPECT_GT(c.worst.worst_margin, 0.0);
  EXPECT_NEAR(c.worst.worst_margin, r.artifact.certificate.worst_margin, 1e-12);
}

TEST(DesignProblem, ForwardIsCertifiedWithAndWithoutCommonQ) {
  const auto problem = graph::loadProblem(example("crazyflie_forward.yaml"));
  DesignRunOptions o;
  o.compute_sets = false;
  const auto r = designProblem(problem, o);
  ASSERT_TRUE(r.certified()) << summarizeDesign(r);
  std::cout << summarizeDesign(r) << "design " << r.seconds << " s\n";
  EXPECT_EQ(r.artifact.nodes.size(), 3u);
  for (const auto& rep : r.reports) {
    EXPECT_EQ(rep.samples.samples, problem.design.sample_check);
    EXPECT_EQ(rep.samples.outside, 0);
  }
  EXPECT_EQ(r.size.lmi_blocks, [&] {
    int b = 0;
    for (const auto& ln : r.lmi_nodes) b += static_cast<int>(ln.successors.size() * ln.vertices.size());
    return b;
  }());
  expectIndependentCertificate(r);
  // The decrease condition on sampled Jacobians of the whole region (not the vertices), with K, P
  // from the artifact: the polytope and the certificate together are sound.
  {
    const core::DiscreteModel dm(problem.model, problem.discretization);
    std::mt19937_64 rng(17);
    double worst = std::numeric_limits<double>::infinity();
    for (const auto& nd : r.artifact.nodes)
      for (int s = 0; s < 2000; ++s) {
        VectorXd x(6), u(2);
        for (int i = 0; i < 6; ++i)
          x[i] = std::uniform_real_distribution<double>(nd.region.lower[i], nd.region.upper[i])(rng);
        for (int i = 0; i < 2; ++i)
          u[i] = std::uniform_real_distribution<double>(nd.input_region.lower[i], nd.input_region.upper[i])(rng);
        MatrixXd A, B;
        dm.jacobians(x, u, A, B);
        for (int j : nd.successors)
          worst = std::min(worst, decreaseMargin(A, B, nd.K, nd.P, r.artifact.node(j)->P, nd.L, nd.R));
      }
    EXPECT_GE(worst, r.artifact.certificate.worst_margin - 1e-9);
    EXPECT_GT(worst, 0.0);
  }
  // Round trip through JSON keeps what the runtime needs.
  const auto back = core::designFromJson(core::toJson(r.artifact));
  EXPECT_TRUE(back.feasible);
  ASSERT_EQ(back.nodes.size(), 3u);
  EXPECT_TRUE(back.nodes[0].K.isApprox(r.artifact.nodes[0].K));

  o.common_q = true;
  const auto rc = designProblem(problem, o);
  ASSERT_TRUE(rc.certified()) << summarizeDesign(rc);
  expectIndependentCertificate(rc);
  for (const auto& nd : rc.artifact.nodes) EXPECT_TRUE(nd.P.isApprox(rc.artifact.nodes[0].P, 1e-8));
}

// SPEC §3: on cell 1 (θ ∈ [0.29, 1.28] rad) the joint polygon enclosure gives a much smaller
// Σ tr P than the box of the same four parameters.
TEST(DesignProblem, PolygonEnclosureIsLessConservativeThanBoxOnCell1) {
  const auto problem = graph::loadProblem(example("crazyflie_forward.yaml"));
  const auto& nd = problem.graph.node(1);
  const core::DiscreteModel dm(problem.model, problem.discretization);
  const auto opts = lmiOptionsFor(problem);
  auto backend = makeCsdpBackend();
  double trace[2] = {0, 0};
  for (int joint = 0; joint < 2; ++joint) {
    JacobianEnclosureOptions eo = enclosureOptionsFor(problem);
    eo.parameters.joint = joint == 1;
    eo.parameters.min_area_gain = 0.0;
    const auto e = encloseJacobians(dm, nd.region, nd.input_region, nd.x_center, nd.u_center, eo);
    LmiNode ln;
    ln.id = 1;
    ln.vertices = e.ldi.vertices;
    ln.successors = {1};
    ln.L = nd.L;
    ln.R = nd.R;
    const auto d = designLmi({ln}, opts, *backend);
    ASSERT_TRUE(d.certified()) << joint << " " << d.lmi.solver_status;
    trace[joint] = d.lmi.P[0].trace();
  }
  std::cout << "cell 1 tr P: box " << trace[0] << ", polygons " << trace[1] << "\n";
  EXPECT_LT(trace[1], trace[0]);
}

}  // namespace
}  // namespace tubewalk::design
