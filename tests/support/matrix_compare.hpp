#pragma once
/// @file matrix_compare.hpp
/// The one matrix-comparison helper of the test suite: |a − b| ≤ abs + rel·|b| entry-wise.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <sstream>

namespace tubewalk::test {

/// Named tolerances used across the suite.
inline constexpr double kTightTol = 1e-12;
inline constexpr double kFiniteDiffTol = 1e-6;

template <class A, class B>
::testing::AssertionResult matricesNear(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b,
                                        double abs_tol, double rel_tol = 0.0) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    return ::testing::AssertionFailure() << "size " << a.rows() << "x" << a.cols() << " vs " << b.rows() << "x"
                                         << b.cols();
  for (Eigen::Index r = 0; r < a.rows(); ++r)
    for (Eigen::Index c = 0; c < a.cols(); ++c) {
      const double x = static_cast<double>(a(r, c));
      const double y = static_cast<double>(b(r, c));
      if (!(std::abs(x - y) <= abs_tol + rel_tol * std::abs(y))) {
        std::ostringstream s;
        s << "entry (" << r << "," << c << "): " << x << " vs " << y << " (|diff| " << std::abs(x - y)
          << " > " << abs_tol << " + " << rel_tol << "*" << std::abs(y) << ")";
        return ::testing::AssertionFailure() << s.str();
      }
    }
  return ::testing::AssertionSuccess();
}

}  // namespace tubewalk::test
