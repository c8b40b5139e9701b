#pragma once
// Jacobians of a map g(x, u) by forward-mode AutoDiff: seeds x and u, evaluates, splits the
// gradients into A = ∂g/∂x (n×n) and B = ∂g/∂u (n×m). Shared by the continuous and discrete maps.
#include "tubewalk/core/types.hpp"

namespace tubewalk::core::detail {

template <class Eval>
void autodiffJacobians(const VectorXd& x, const VectorXd& u, const Eval& eval, MatrixXd& A, MatrixXd& B) {
  const Index n = x.size();
  const Index m = u.size();
  VectorX<AutoDiff> xa(n), ua(m), fa(n);
  for (Index i = 0; i < n; ++i) xa[i] = AutoDiff(x[i], n + m, i);
  for (Index i = 0; i < m; ++i) ua[i] = AutoDiff(u[i], n + m, n + i);
  eval(xa, ua, fa);
  A.resize(n, n);
  B.resize(n, m);
  for (Index r = 0; r < n; ++r) {
    VectorXd g = fa[r].derivatives();
    if (g.size() == 0) g = VectorXd::Zero(n + m);  // constant output
    A.row(r) = g.head(n).transpose();
    B.row(r) = g.tail(m).transpose();
  }
}

}  // namespace tubewalk::core::detail
