// Forward drone problem: the tube sets are a reported infeasibility (not a crash), and the
// reported lower bound is real: a worst-case disturbance sequence of the nominal loop drives
// the error past the state bound.
#include <gtest/gtest.h>

#include "drone_tube_support.hpp"

using namespace tubewalk;

TEST(SetsDrone, ForwardProblemTubeInfeasibilityIsReportedAndReal) {
  const test::DroneTubeCase c = test::designDroneTube("crazyflie_forward.yaml");
  const design::DesignResult& dr = c.dr;
  ASSERT_TRUE(dr.certified());
  const design::TubeSetInput& in = c.in;
  const design::TubeSetResult& r = c.sets;
  const std::string summary = design::summarizeTubeSets(r, dr.artifact.state_names);
  ASSERT_EQ(r.status, design::TubeSetStatus::kInfeasible) << summary;
  EXPECT_NE(r.message.find("state constraint"), std::string::npos) << r.message;
  EXPECT_GT(r.rpi_lower_bound, 1.0);
  // Independent evidence: e⁺ = Φ e + w with w the maximiser of the support of W in (Φᵀ)^(N−1−k) e_j
  // reaches the bound within N steps for some node with a self-loop and some coordinate.
  bool exceeded = false;
  for (std::size_t i = 0; i < in.nodes.size() && !exceeded; ++i) {
    const auto& nd = in.nodes[i];
    const MatrixXd Phi = nd.ldi.A_nominal - nd.ldi.B_nominal * nd.K;
    const core::Box& W = r.nodes[i].effective;
    for (Index j = 0; j < 6 && !exceeded; ++j)
      for (int sign : {1, -1}) {
        const int N = 20000;
        std::vector<VectorXd> dirs(N);
        dirs[N - 1] = sign * VectorXd::Unit(6, j);
        for (int k = N - 2; k >= 0; --k) dirs[static_cast<std::size_t>(k)] = Phi.transpose() * dirs[static_cast<std::size_t>(k) + 1];
        VectorXd e = VectorXd::Zero(6);
        for (int k = 0; k < N; ++k) {
          VectorXd w(6);
          for (Index q = 0; q < 6; ++q) w[q] = dirs[static_cast<std::size_t>(k)][q] >= 0 ? W.upper[q] : W.lower[q];
          e = Phi * e + w;
        }
        const double bound = sign > 0 ? in.state_error.upper[j] : -in.state_error.lower[j];
        if (sign * e[j] > bound) exceeded = true;
      }
  }
  EXPECT_TRUE(exceeded) << summary;
}
