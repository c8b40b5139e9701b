#include "tubewalk/design/certificate.hpp"

#include <Eigen/Dense>
#include <limits>
#include <map>

namespace tubewalk::design {

double decreaseMargin(const MatrixXd& A, const MatrixXd& B, const MatrixXd& K, const MatrixXd& Pk, const MatrixXd& Pj,
                      const MatrixXd& L, const MatrixXd& R) {
  const MatrixXd Phi = A - B * K;
  MatrixXd M = Pk - Phi.transpose() * Pj * Phi - L - K.transpose() * R * K;
  M = (0.5 * (M + M.transpose())).eval();  // eval: M is read transposed while it is written (Eigen aliasing)
  if (!M.allFinite()) return -std::numeric_limits<double>::infinity();
  Eigen::SelfAdjointEigenSolver<MatrixXd> es(M, Eigen::EigenvaluesOnly);
  return es.eigenvalues().minCoeff();
}

CertificateResult checkCertificate(const std::vector<LmiNode>& nodes, const std::vector<MatrixXd>& K,
                                   const std::vector<MatrixXd>& P) {
  CertificateResult r;
  r.worst.worst_margin = std::numeric_limits<double>::infinity();
  std::map<int, std::size_t> pos;
  for (std::size_t k = 0; k < nodes.size(); ++k) pos[nodes[k].id] = k;
  r.node_margin.assign(nodes.size(), std::numeric_limits<double>::infinity());
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    const auto& nd = nodes[k];
    for (int j : nd.successors) {
      const auto it = pos.find(j);
      const MatrixXd& Pj = it == pos.end() ? P[k] : P[it->second];
      for (std::size_t v = 0; v < nd.vertices.size(); ++v) {
        const double mg = decreaseMargin(nd.vertices[v].A, nd.vertices[v].B, K[k], P[k], Pj, nd.L, nd.R);
        ++r.checked;
        r.node_margin[k] = std::min(r.node_margin[k], mg);
        if (mg < r.worst.worst_margin || r.worst.node < 0) {
          r.worst.worst_margin = mg;
          r.worst.node = nd.id;
          r.worst.successor = j;
          r.worst.vertex = static_cast<int>(v);
        }
      }
    }
  }
  r.worst.holds = r.checked > 0 && r.worst.worst_margin > 0.0;
  if (r.checked == 0) r.worst.worst_margin = 0.0;
  return r;
}

bool solveDare(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R, MatrixXd& P, MatrixXd& K,
               int max_iterations, double tolerance) {
  const Index n = A.rows();
  MatrixXd Ak = A;
  MatrixXd Gk = B * R.llt().solve(B.transpose());
  MatrixXd Hk = Q;
  const MatrixXd I = MatrixXd::Identity(n, n);
  bool converged = false;
  for (int it = 0; it < max_iterations; ++it) {
    const Eigen::PartialPivLU<MatrixXd> W(I + Gk * Hk);
    const MatrixXd WA = W.solve(Ak);
    const MatrixXd WG = W.solve(Gk);
    const MatrixXd Hn = Hk + Ak.transpose() * Hk * WA;
    Gk = Gk + Ak * WG * Ak.transpose();
    Ak = Ak * WA;
    const double change = (Hn - Hk).norm();
    Hk = 0.5 * (Hn + Hn.transpose());
    if (!Hk.allFinite()) return false;
    if (change <= tolerance * std::max(1.0, Hk.norm())) {
      converged = true;
      break;
    }
  }
  P = Hk;
  K = (R + B.transpose() * P * B).ldlt().solve(B.transpose() * P * A);
  return converged;
}

}  // namespace tubewalk::design
