// Plant: RK4 sub-steps against a much finer integration, Coriolis independent of the design,
// saturation, seeded disturbances inside D (uniform) and at its vertices (worst case).
#include <gtest/gtest.h>

#include "drone_fixture.hpp"
#include "matrix_compare.hpp"
#include "tubewalk/core/crazyflie.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/runtime/plant.hpp"

namespace tubewalk::test {
namespace {

using runtime::DisturbanceMode;
using runtime::Plant;
using runtime::PlantOptions;

Eigen::VectorXd movingState() { return (Eigen::VectorXd(6) << 0.1, -0.2, 0.4, 0.5, -0.3, 0.05).finished(); }
Eigen::VectorXd someInput() { return (Eigen::VectorXd(2) << 0.4, 1.5).finished(); }

TEST(Plant, Rk4SubstepsConvergeToAFineIntegrationOfTheRequestedModel) {
  const core::DesignArtifact d = lqrArtifact(1);
  for (bool coriolis : {false, true}) {
    auto model = runtime::plantModel(d, coriolis);
    EXPECT_EQ(model->parameters().at("coriolis"), coriolis ? 1.0 : 0.0);
    PlantOptions o;
    o.substeps = 10;
    Plant plant(model, kSampleTime, o);
    // Independent reference: explicit Euler with 200 000 steps (error O(h) ≈ 1e-7 here).
    Eigen::VectorXd x = movingState(), xd(6);
    const int fine = 200000;
    for (int i = 0; i < fine; ++i) {
      model->rhs(x, someInput(), xd);
      x += (kSampleTime / fine) * xd;
    }
    Eigen::VectorXd xn;
    plant.step(movingState(), someInput(), xn);
    EXPECT_TRUE(matricesNear(xn, x, 1e-6)) << "coriolis " << coriolis;
  }
  // The two plants differ (the option really reaches the model).
  Plant a(runtime::plantModel(d, false), kSampleTime, {});
  Plant b(runtime::plantModel(d, true), kSampleTime, {});
  Eigen::VectorXd xa, xb;
  a.step(movingState(), someInput(), xa);
  b.step(movingState(), someInput(), xb);
  EXPECT_GT((xa - xb).norm(), 1e-4);
}

TEST(Plant, SaturatesToTheInputLimits) {
  const core::DesignArtifact d = lqrArtifact(1);
  PlantOptions o;
  o.input_limits = d.sets.input_limits;
  Plant p(runtime::plantModel(d), kSampleTime, o);
  Eigen::VectorXd u(2), us, applied, x1, x2;
  u << 0.9, -4.0;
  p.step(Eigen::VectorXd::Zero(6), u, x1, &applied);
  EXPECT_DOUBLE_EQ(applied[0], 0.6);
  EXPECT_DOUBLE_EQ(applied[1], -3.0);
  p.step(Eigen::VectorXd::Zero(6), applied, x2);
  EXPECT_TRUE(matricesNear(x1, x2, 0.0));
}

TEST(Plant, DisturbancesAreSeededAndInsideD) {
  const core::DesignArtifact d = lqrArtifact(1);
  PlantOptions o;
  o.disturbance = DisturbanceMode::kUniform;
  Eigen::VectorXd lo(6), hi(6);
  lo << -1e-3, -2e-3, -1e-4, -5e-3, -5e-3, 0.0;
  hi << 2e-3, 1e-3, 1e-4, 5e-3, 1e-2, 0.0;
  o.disturbance_box = core::Box(lo, hi);
  o.seed = 42;
  Plant p1(runtime::plantModel(d), kSampleTime, o), p2(runtime::plantModel(d), kSampleTime, o);
  Eigen::VectorXd w1, w2, mean = Eigen::VectorXd::Zero(6);
  const int samples = 4000;
  for (int i = 0; i < samples; ++i) {
    p1.drawDisturbance(w1);
    p2.drawDisturbance(w2);
    ASSERT_TRUE(matricesNear(w1, w2, 0.0));
    ASSERT_TRUE(o.disturbance_box.contains(w1));
    mean += w1 / samples;
  }
  // Uniform: the sample mean is near the centre (6σ band of the mean).
  const Eigen::VectorXd sigma_mean = (hi - lo) / std::sqrt(12.0 * samples);
  EXPECT_TRUE(((mean - 0.5 * (lo + hi)).cwiseAbs().array() <= 6.0 * sigma_mean.array() + 1e-15).all());

  o.disturbance = DisturbanceMode::kVertex;
  Plant pv(runtime::plantModel(d), kSampleTime, o);
  int upper_hits = 0;
  for (int i = 0; i < 1000; ++i) {
    pv.drawDisturbance(w1);
    for (int j = 0; j < 6; ++j) ASSERT_TRUE(w1[j] == lo[j] || w1[j] == hi[j]);
    upper_hits += w1[0] == hi[0] ? 1 : 0;
  }
  EXPECT_GT(upper_hits, 400);
  EXPECT_LT(upper_hits, 600);
  // A different seed, a different sequence.
  o.seed = 43;
  o.disturbance = DisturbanceMode::kUniform;
  Plant p3(runtime::plantModel(d), kSampleTime, o);
  Plant p4(runtime::plantModel(d), kSampleTime, [&] { PlantOptions q = o; q.seed = 42; return q; }());
  p3.drawDisturbance(w1);
  p4.drawDisturbance(w2);
  EXPECT_FALSE(matricesNear(w1, w2, 0.0));
}

TEST(Plant, RefusesBadOptions) {
  const core::DesignArtifact d = lqrArtifact(1);
  PlantOptions o;
  o.disturbance = DisturbanceMode::kUniform;  // without a box
  EXPECT_THROW(Plant(runtime::plantModel(d), kSampleTime, o), InputError);
  o = PlantOptions{};
  o.substeps = 0;
  EXPECT_THROW(Plant(runtime::plantModel(d), kSampleTime, o), InputError);
  EXPECT_THROW((void)runtime::parseDisturbanceMode("gaussian"), InputError);
  core::DesignArtifact pend = d;
  pend.model = "pendulum";
  pend.model_parameters.clear();
  EXPECT_THROW((void)runtime::plantModel(pend, true), InputError);  // no coriolis option
}

}  // namespace
}  // namespace tubewalk::test
