// Jacobian polytopes: containment of 10 000 sampled Jacobians per node, interval ⊇ parametric,
// vertex counts, and that the sampling check does fail on a polytope that is too small.
#include <gtest/gtest.h>

#include <numbers>

#include "tubewalk/core/crazyflie.hpp"
#include "tubewalk/core/discretization.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/core/pendulum.hpp"
#include "tubewalk/design/jacobian_polytope.hpp"

namespace tubewalk::design {
namespace {

constexpr int kSamples = 10000;

core::Box droneRegion(double theta_center, double half_cell, double margin, double v) {
  VectorXd lo(6), hi(6);
  lo << -0.3, -0.2, theta_center - half_cell - margin, -v, -v, -0.5;
  hi << 0.3, 0.2, theta_center + half_cell + margin, v, v, 0.5;
  return {lo, hi};
}
core::Box droneInputs() {
  VectorXd lo(2), hi(2);
  lo << 0.0, -3.0;
  hi << 0.6, 3.0;
  return {lo, hi};
}

core::DiscreteModel drone(bool coriolis = false, core::DiscretizationMethod method = core::DiscretizationMethod::kEuler,
                          int substeps = 1) {
  core::CrazyflieLongitudinal::Parameters p;
  p.coriolis = coriolis;
  core::Discretization d;
  d.method = method;
  d.substeps = substeps;
  return core::DiscreteModel(std::make_shared<core::CrazyflieLongitudinal>(p), d);
}

TEST(JacobianPolytope, DroneBoxParametrisationHas16VerticesAndContainsSamples) {
  const auto dm = drone();
  JacobianEnclosureOptions o;
  o.parameters.joint = false;
  for (int cell = 0; cell < 8; ++cell) {
    const double c = cell * std::numbers::pi / 4;
    const auto xs = droneRegion(c, std::numbers::pi / 8, 0.1, 0.5);
    VectorXd xc = VectorXd::Zero(6), uc(2);
    xc[2] = c;
    uc << 0.3, 0.0;
    const auto e = encloseJacobians(dm, xs, droneInputs(), xc, uc, o);
    EXPECT_EQ(e.method, "parametric");
    EXPECT_EQ(e.ldi.vertices.size(), 16u);
    const auto chk = checkSampledJacobians(dm, e, xs, droneInputs(), kSamples, 100 + cell);
    EXPECT_EQ(chk.samples, kSamples);
    EXPECT_EQ(chk.outside, 0) << "cell " << cell << " worst " << chk.worst_violation;
    EXPECT_LT(chk.worst_residual, 1e-12);
  }
}

TEST(JacobianPolytope, DroneJointPolygonsContainSamplesInEveryCell) {
  const auto dm = drone();
  for (int cell = 0; cell < 8; ++cell) {
    const double c = cell * std::numbers::pi / 4;
    const auto xs = droneRegion(c, std::numbers::pi / 8, 0.1, 0.5);
    const auto e = encloseJacobians(dm, xs, droneInputs(), VectorXd::Zero(6), VectorXd::Zero(2), {});
    ASSERT_EQ(e.groups.size(), 2u);
    // 0.985 rad arc in pieces of at most 30°: 2 pieces → 2 end points + 2 tangent intersections
    // (clipping by the interval box removes too little area to pay for its extra vertices).
    EXPECT_EQ(e.groups[0].vertices.size(), 4u) << e.groups[0].description;
    const auto chk = checkSampledJacobians(dm, e, xs, droneInputs(), kSamples, 200 + cell);
    EXPECT_EQ(chk.outside, 0) << "cell " << cell << " worst " << chk.worst_violation;
  }
}

TEST(JacobianPolytope, CoriolisParametrisationContainsSamples) {
  const auto dm = drone(true);
  const auto xs = droneRegion(0.0, std::numbers::pi / 8, 0.1, 0.5);
  const auto e = encloseJacobians(dm, xs, droneInputs(), VectorXd::Zero(6), VectorXd::Zero(2), {});
  EXPECT_EQ(e.groups.size(), 5u);
  const auto chk = checkSampledJacobians(dm, e, xs, droneInputs(), kSamples, 3);
  EXPECT_EQ(chk.outside, 0) << chk.worst_violation;
  EXPECT_LT(chk.worst_residual, 1e-12);
}

TEST(JacobianPolytope, IntervalEnclosureIsSupersetOfParametricPolytope) {
  for (bool cor : {false, true}) {
    const auto dm = drone(cor);
    for (int cell : {0, 1, 2, 5}) {
      const double c = cell * std::numbers::pi / 4;
      const auto xs = droneRegion(c, std::numbers::pi / 8, 0.1, 0.5);
      const auto iv = intervalEnclosure(dm, xs, droneInputs(), false);
      // The box parametrisation (16 vertices) always; the joint polygons when clipped by their
      // interval boxes (min_area_gain 0), else they may leave the box while enclosing the arc.
      for (bool joint : {false, true}) {
        core::ParameterEnclosureOptions po;
        po.joint = joint;
        po.min_area_gain = 0.0;
        const auto pe = parametricEnclosure(dm, xs, droneInputs(), po);
        for (const auto& v : pe.ldi.vertices) {
          // The joint polygons may exceed the interval box by the clipping slack 1e-9 (× T_s g).
          const double tol = 1e-8;
          EXPECT_TRUE(((v.A - iv.A_lower).array() >= -tol).all() && ((iv.A_upper - v.A).array() >= -tol).all())
              << "cell " << cell << " joint " << joint << " cor " << cor;
          EXPECT_TRUE(((v.B - iv.B_lower).array() >= -tol).all() && ((iv.B_upper - v.B).array() >= -tol).all());
        }
      }
    }
  }
}

TEST(JacobianPolytope, IntervalEnclosureContainsSamplesForEulerRk4AndPendulum) {
  const auto xs = droneRegion(0.3, 0.2, 0.05, 0.3);
  JacobianEnclosureOptions o;
  o.method = JacobianEnclosureMethod::kInterval;
  o.vertex_warning = 64;
  const auto e = encloseJacobians(drone(), xs, droneInputs(), VectorXd::Zero(6), VectorXd::Zero(2), o);
  EXPECT_EQ(e.method, "interval");
  EXPECT_EQ(e.varying_entries, 8);
  EXPECT_EQ(e.ldi.vertices.size(), std::size_t{1} << e.varying_entries);
  EXPECT_FALSE(e.warnings.empty());  // 256 > 64 vertices
  EXPECT_EQ(checkSampledJacobians(drone(), e, xs, droneInputs(), kSamples, 4).outside, 0);

  // RK4 couples every entry (48 vary): bounds only, still containing every sample.
  const auto rk4 = drone(false, core::DiscretizationMethod::kRk4, 2);
  const auto eb = intervalEnclosure(rk4, xs, droneInputs(), false);
  EXPECT_GT(eb.varying_entries, 16);
  const auto cb = checkSampledJacobians(rk4, eb, xs, droneInputs(), kSamples, 8);
  EXPECT_EQ(cb.outside, 0) << cb.worst_violation;

  core::Discretization d;
  d.method = core::DiscretizationMethod::kRk4;
  d.substeps = 3;
  d.sample_time = 0.05;
  const core::DiscreteModel pend(std::make_shared<core::Pendulum>(), d);
  const core::Box px(VectorXd::Constant(2, -1.0), VectorXd::Constant(2, 1.0));
  const core::Box pu(VectorXd::Constant(1, -2.0), VectorXd::Constant(1, 2.0));
  const auto pe = encloseJacobians(pend, px, pu, VectorXd::Zero(2), VectorXd::Zero(1), {});
  EXPECT_EQ(pe.method, "interval");
  const auto pc = checkSampledJacobians(pend, pe, px, pu, kSamples, 5);
  EXPECT_EQ(pc.outside, 0) << pc.worst_violation;
}

TEST(JacobianPolytope, SampleCheckFailsOnTooSmallPolytope) {
  const auto dm = drone();
  const auto small = droneRegion(0.0, 0.1, 0.0, 0.1);
  const auto big = droneRegion(0.0, 0.4, 0.0, 0.5);
  const auto e = encloseJacobians(dm, small, droneInputs(), VectorXd::Zero(6), VectorXd::Zero(2), {});
  EXPECT_GT(checkSampledJacobians(dm, e, big, droneInputs(), 2000, 6).outside, 0);
  const auto iv = intervalEnclosure(dm, small, droneInputs(), false);
  auto ivc = iv;
  ivc.method = "interval";
  EXPECT_GT(checkSampledJacobians(dm, ivc, big, droneInputs(), 2000, 7).outside, 0);
}

TEST(JacobianPolytope, BadRequestsGiveClearErrors) {
  const auto rk4 = drone(false, core::DiscretizationMethod::kRk4, 1);
  const auto xs = droneRegion(0.0, 0.4, 0.1, 0.5);
  JacobianEnclosureOptions o;
  o.method = JacobianEnclosureMethod::kParametric;
  try {
    (void)encloseJacobians(rk4, xs, droneInputs(), VectorXd::Zero(6), VectorXd::Zero(2), o);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "design.enclosure");
  }
  auto bad = xs;
  bad.lower[3] = 1.0;  // lower > upper
  EXPECT_THROW((void)encloseJacobians(drone(), bad, droneInputs(), VectorXd::Zero(6), VectorXd::Zero(2), {}),
               InputError);
  o.method = JacobianEnclosureMethod::kInterval;
  o.max_varying_entries = 3;
  EXPECT_THROW((void)encloseJacobians(drone(), xs, droneInputs(), VectorXd::Zero(6), VectorXd::Zero(2), o), InputError);
}

}  // namespace
}  // namespace tubewalk::design
