#pragma once
/// @file certificate.hpp
/// The decrease certificate of a design (SPEC §4), recomputed in double precision from K and P
/// alone, independently of the solver: for every node k, successor j ∈ N⁺(k) and vertex (A, B)
///   λ_min(P_k − Φᵀ P_j Φ − L_k − K_kᵀ R_k K_k) > 0,   Φ = A − B K_k.
/// A design is a success only if this holds.
#include <vector>

#include "tubewalk/core/design_artifact.hpp"
#include "tubewalk/design/lmi.hpp"

namespace tubewalk::design {

struct CertificateResult {
  core::CertificateInfo worst;          ///< holds, worst margin and where
  std::vector<double> node_margin;      ///< per node (input order): min over its (j, vertex)
  int checked = 0;                      ///< number of (k, j, vertex) triples
};

/// @param nodes LMI data (vertices, successors, L, R) in physical units
/// @param K per node m×n, @param P per node n×n (same order as nodes)
[[nodiscard]] CertificateResult checkCertificate(const std::vector<LmiNode>& nodes, const std::vector<MatrixXd>& K,
                                                 const std::vector<MatrixXd>& P);

/// Margin of one triple.
[[nodiscard]] double decreaseMargin(const MatrixXd& A, const MatrixXd& B, const MatrixXd& K, const MatrixXd& Pk,
                                    const MatrixXd& Pj, const MatrixXd& L, const MatrixXd& R);

/// Stabilising solution of the discrete algebraic Riccati equation
///   P = AᵀPA − AᵀPB (R + BᵀPB)⁻¹ BᵀPA + Q
/// by the structure-preserving doubling algorithm (independent of the SDP), and the LQR gain
/// K = (R + BᵀPB)⁻¹ BᵀPA. Returns false if it does not converge in `max_iterations`.
bool solveDare(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R, MatrixXd& P, MatrixXd& K,
               int max_iterations = 200, double tolerance = 1e-14);

}  // namespace tubewalk::design
