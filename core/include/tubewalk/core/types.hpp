#pragma once
/// @file types.hpp
/// Eigen aliases shared by every module.
#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

namespace tubewalk {

using Index = Eigen::Index;
template <class S>
using VectorX = Eigen::Matrix<S, Eigen::Dynamic, 1>;
template <class S>
using MatrixX = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
using Eigen::MatrixXd;
using Eigen::VectorXd;

/// Forward-mode automatic differentiation scalar (value + dynamic gradient).
using AutoDiff = Eigen::AutoDiffScalar<Eigen::VectorXd>;

}  // namespace tubewalk
