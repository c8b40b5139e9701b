#include <gtest/gtest.h>

#include <random>

#include "tubewalk/core/sets.hpp"

namespace tubewalk::core {
namespace {

TEST(Box, SupportFunctionIsMaxOverVertices) {
  Box b(VectorXd::Constant(3, -1.0), (VectorXd(3) << 2.0, 0.5, 1.0).finished());
  std::mt19937 rng(3);
  std::normal_distribution<double> N;
  for (int t = 0; t < 50; ++t) {
    VectorXd d(3);
    for (int i = 0; i < 3; ++i) d[i] = N(rng);
    double best = -1e300;
    for (unsigned k = 0; k < 8; ++k) best = std::max(best, d.dot(b.vertex(k)));
    EXPECT_NEAR(b.support(d), best, 1e-12);
  }
  EXPECT_TRUE(b.contains(b.center()));
  EXPECT_FALSE(b.contains(VectorXd::Constant(3, 3.0)));
  EXPECT_FALSE(b.empty());
  EXPECT_TRUE(Box(VectorXd::Ones(1), VectorXd::Zero(1)).empty());
}

TEST(HPolytope, FromBoxContainsExactlyTheBox) {
  Box b = Box::symmetric((VectorXd(2) << 1.0, 2.0).finished());
  HPolytope p = HPolytope::fromBox(b);
  EXPECT_EQ(p.rows(), 4);
  EXPECT_TRUE(p.contains((VectorXd(2) << 1.0, -2.0).finished()));
  EXPECT_FALSE(p.contains((VectorXd(2) << 1.01, 0.0).finished()));
  EXPECT_TRUE(p.contains((VectorXd(2) << 1.01, 0.0).finished(), 0.02));
}

}  // namespace
}  // namespace tubewalk::core
