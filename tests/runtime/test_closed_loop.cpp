// Closed loop with LQR-based data: the CrazyFlie hovers, recovers from a 0.2 m altitude step and
// a 0.2 m step in x, with the RK4 plant (Coriolis on while the design model has it off) and
// seeded disturbances; errors become small, inputs stay within the limits, the QP is used.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "drone_fixture.hpp"
#include "matrix_compare.hpp"
#include "tubewalk/runtime/simulator.hpp"

namespace tubewalk::test {
namespace {

using runtime::Plant;
using runtime::PlantOptions;
using runtime::Scheduler;
using runtime::SimulationOptions;
using runtime::TubeMpc;

constexpr int kSamples = 400;  // 16 s at 25 Hz

struct LoopRun {
  runtime::SimulationLog log;
  runtime::SimulationSummary sum;
};

LoopRun run(const Eigen::VectorXd& offset, bool coriolis, runtime::DisturbanceMode dist, double w,
        core::TerminalMode terminal = core::TerminalMode::kSet) {
  const core::DesignArtifact d = lqrArtifact(1, true, terminal);
  TubeMpc mpc(Scheduler(d, hoverReference(kSamples)));
  PlantOptions po;
  po.substeps = 10;
  po.disturbance = dist;
  po.disturbance_box = core::Box::symmetric(Eigen::VectorXd::Constant(6, w));
  po.seed = 7;
  po.input_limits = d.sets.input_limits;
  Plant plant(runtime::plantModel(d, coriolis), kSampleTime, po);
  SimulationOptions so;
  so.initial_offset = offset;
  LoopRun r;
  r.log = runtime::simulate(mpc, plant, so);
  r.sum = runtime::summarize(r.log, d.angle_states);
  return r;
}

void expectInputsWithinLimits(const runtime::SimulationLog& log) {
  for (const auto& u : log.u) {
    ASSERT_GE(u[0], 0.0);
    ASSERT_LE(u[0], 0.6);
    ASSERT_GE(u[1], -3.0);
    ASSERT_LE(u[1], 3.0);
  }
}

TEST(ClosedLoop, HoversInPlace) {
  const LoopRun r = run(Eigen::VectorXd::Zero(6), false, runtime::DisturbanceMode::kNone, 0.0);
  EXPECT_EQ(r.sum.samples, kSamples);
  EXPECT_EQ(r.sum.fallback, 0);
  EXPECT_LT(r.sum.max_abs_error.maxCoeff(), 1e-6);
  EXPECT_TRUE(matricesNear(r.log.u.back(), hoverInput(), 1e-6));
}

TEST(ClosedLoop, RecoversFromAnAltitudeStep) {
  Eigen::VectorXd off = Eigen::VectorXd::Zero(6);
  off[1] = 0.2;
  for (bool coriolis : {false, true}) {
    const LoopRun r = run(off, coriolis, runtime::DisturbanceMode::kNone, 0.0);
    EXPECT_EQ(r.sum.fallback, 0) << "coriolis " << coriolis;
    EXPECT_EQ(r.sum.invalid, 0);
    EXPECT_NEAR(r.sum.max_abs_error[1], 0.2, 1e-12);  // the largest altitude error is the initial one
    EXPECT_LT(r.sum.final_error.cwiseAbs().maxCoeff(), 2e-3) << r.sum.final_error.transpose();
    expectInputsWithinLimits(r.log);
    // It reacts: thrust below hover at first (the drone is too high).
    EXPECT_LT(r.log.u[0][0], hoverInput()[0]);
  }
}

TEST(ClosedLoop, RecoversFromAStepInX) {
  Eigen::VectorXd off = Eigen::VectorXd::Zero(6);
  off[0] = 0.2;
  const LoopRun r = run(off, true, runtime::DisturbanceMode::kNone, 0.0);
  EXPECT_EQ(r.sum.fallback, 0);
  EXPECT_LT(r.sum.final_error.cwiseAbs().maxCoeff(), 2e-3) << r.sum.final_error.transpose();
  EXPECT_LE(r.sum.max_abs_error[2], 0.3);  // pitch stays in the constraint ΔX
  EXPECT_GT(r.sum.max_abs_error[2], 1e-3); // it had to pitch to move back
  expectInputsWithinLimits(r.log);
}

TEST(ClosedLoop, TracksAConstantSpeedReferenceAcrossNodes) {
  // x_ref: forward at 0.1 m/s, level (a trajectory of the model with u_ref = hover); the walk
  // crosses nodes 0 -> 1 -> 2 and the prediction uses the Jacobians at v_f = 0.1.
  const core::DesignArtifact d = lqrArtifact(3, true, core::TerminalMode::kSet);
  std::vector<int> walk(300, 0);
  for (std::size_t k = 100; k < walk.size(); ++k) walk[k] = k < 200 ? 1 : 2;
  core::Reference ref = hoverReference(300, walk);
  for (int k = 0; k < 300; ++k) {
    ref.x[static_cast<std::size_t>(k)][0] = 0.1 * k * kSampleTime;
    ref.x[static_cast<std::size_t>(k)][3] = 0.1;
  }
  TubeMpc mpc(Scheduler(d, ref));
  EXPECT_NEAR(mpc.scheduler().A(10)(1, 2), -0.1 * kSampleTime, 1e-12);  // ∂z⁺/∂θ = −T_s v_f
  PlantOptions po;
  po.input_limits = d.sets.input_limits;
  Plant plant(runtime::plantModel(d, true), kSampleTime, po);
  SimulationOptions so;
  so.initial_offset = Eigen::VectorXd::Zero(6);
  so.initial_offset[1] = -0.1;
  so.steps = 300;  // ends at the reference's last sample: no hold, the reference keeps moving
  const runtime::SimulationLog log = runtime::simulate(mpc, plant, so);
  const runtime::SimulationSummary s = runtime::summarize(log, d.angle_states);
  EXPECT_EQ(s.fallback, 0);
  EXPECT_EQ(log.node[150], 1);
  EXPECT_EQ(log.node[250], 2);
  EXPECT_LT(s.final_error.cwiseAbs().maxCoeff(), 3e-3) << s.final_error.transpose();
  expectInputsWithinLimits(log);
}

TEST(ClosedLoop, StaysCloseUnderSeededDisturbances) {
  Eigen::VectorXd off = Eigen::VectorXd::Zero(6);
  off[1] = 0.2;
  for (auto mode : {runtime::DisturbanceMode::kUniform, runtime::DisturbanceMode::kVertex}) {
    const LoopRun a = run(off, true, mode, 1e-4);
    const LoopRun b = run(off, true, mode, 1e-4);
    EXPECT_TRUE(matricesNear(a.log.x.back(), b.log.x.back(), 0.0));  // seeded: reproducible
    EXPECT_EQ(a.sum.fallback, 0);
    EXPECT_LT(a.sum.final_error.head(2).cwiseAbs().maxCoeff(), 0.02) << a.sum.final_error.transpose();
    expectInputsWithinLimits(a.log);
  }
}

TEST(ClosedLoop, LogsEverySampleToCsv) {
  Eigen::VectorXd off = Eigen::VectorXd::Zero(6);
  off[1] = 0.2;
  const LoopRun r = run(off, false, runtime::DisturbanceMode::kNone, 0.0, core::TerminalMode::kNone);
  const std::string csv = runtime::toCsv(r.log);
  std::istringstream in(csv);
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header,
            "t,x_x,x_z,x_theta,x_v_f,x_v_u,x_iz,x_ref_x,x_ref_z,x_ref_theta,x_ref_v_f,x_ref_v_u,x_ref_iz,u_T,u_omega,"
            "u_ref_T,u_ref_omega,node,status,qp_status,iterations,solve_time,xbar0_x,xbar0_z,xbar0_theta,xbar0_v_f,"
            "xbar0_v_u,xbar0_iz,ubar0_T,ubar0_omega");
  int rows = 0;
  std::string first;
  while (std::getline(in, line)) {
    if (rows == 0) first = line;
    ++rows;
  }
  EXPECT_EQ(rows, kSamples);
  // First row: t = 0, z = 0.2, node 0, status optimal.
  EXPECT_EQ(first.rfind("0,0,0.20000000000000001,", 0), 0u) << first;
  EXPECT_NE(first.find(",0,optimal,solved,"), std::string::npos) << first;
  // x̄₀, ū₀ are the QP's: the applied input of the first row is u_ref + ū₀ − K (Δx − x̄₀).
  std::vector<std::string> cells;
  {
    std::stringstream ss(first);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
  }
  ASSERT_EQ(cells.size(), 30u) << first;
  const auto num = [&](std::size_t i) { return std::stod(cells[i]); };
  Eigen::VectorXd dx(6), xbar(6), ubar(2), u(2), uref(2);
  for (int i = 0; i < 6; ++i) dx[i] = num(1 + i) - num(7 + i), xbar[i] = num(22 + i);
  for (int j = 0; j < 2; ++j) u[j] = num(13 + j), uref[j] = num(15 + j), ubar[j] = num(28 + j);
  ASSERT_TRUE(xbar.allFinite() && ubar.allFinite());
  const core::DesignArtifact d = lqrArtifact(1, true, core::TerminalMode::kNone);
  const Eigen::VectorXd expect = uref + ubar - d.nodes[0].K * (dx - xbar);
  EXPECT_NEAR(u[0], expect[0], 1e-9);
  EXPECT_NEAR(u[1], expect[1], 1e-9);
}

}  // namespace
}  // namespace tubewalk::test
