#include "tubewalk/core/jacobian_correction.hpp"

#include "tubewalk/core/assert.hpp"

namespace tubewalk::core {

VectorXd correctionFeatures(const AffineJacobianParametrization& par, const VectorXd& x, const VectorXd& u) {
  const VectorXd p = par.evaluate(x, u);
  VectorXd phi = VectorXd::Ones(1 + p.size() + u.size());
  phi.segment(1, p.size()) = p;
  phi.tail(u.size()) = u;
  return phi;
}

MatrixXd correctionAt(const MatrixXd& C, const VectorXd& features, Index n) {
  TUBEWALK_DEMAND(n > 0 && C.rows() == features.size() * n, "correctionAt: C must have (1 + p + m) n rows");
  MatrixXd D = MatrixXd::Zero(n, C.cols());
  for (Index j = 0; j < features.size(); ++j) D += features[j] * C.middleRows(j * n, n);
  return D;
}

void applyJacobianCorrection(const AffineJacobianParametrization& par, const MatrixXd& C, const VectorXd& x,
                             const VectorXd& u, MatrixXd& A, MatrixXd& B) {
  if (C.size() == 0) return;
  const Index n = A.rows(), m = B.cols();
  TUBEWALK_DEMAND(C.cols() == n + m, "applyJacobianCorrection: C must have n + m columns");
  const MatrixXd D = correctionAt(C, correctionFeatures(par, x, u), n);
  A += D.leftCols(n);
  B += D.rightCols(m);
}

}  // namespace tubewalk::core
