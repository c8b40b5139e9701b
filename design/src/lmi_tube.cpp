// Tube-aware gains (issue 13), TubeLmiOptions / solveTubeGains in lmi.hpp: an invariant-ellipsoid
// synthesis under each node's W, then the decrease condition of (9) for the gains it gives.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "tubewalk/core/error.hpp"
#include "tubewalk/design/lmi.hpp"

namespace tubewalk::design {
namespace {

int symIndex(int n, int a, int b) {
  if (a > b) std::swap(a, b);
  return a * n - a * (a - 1) / 2 + (b - a);
}

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

void validateTube(const TubeLmiOptions& t, std::size_t nodes, int n, int m) {
  if (!(t.contraction > 0.0 && t.contraction < 1.0))
    throw InputError("design.tube_contractions", num(t.contraction), "must be in (0, 1)");
  if (t.state_error.size() != n)
    throw InputError("bounds.state_error", std::to_string(t.state_error.size()) + " entries", "tube-aware gains need one bound per state");
  for (Index i = 0; i < n; ++i)
    if (!(t.state_error[i] > 0.0 && std::isfinite(t.state_error[i])))
      throw InputError("bounds.state_error[" + std::to_string(i) + "]", num(t.state_error[i]), "tube-aware gains need a finite bound > 0");
  if (t.input_error.size() != 0 && t.input_error.size() != m)
    throw InputError("bounds.input_error", std::to_string(t.input_error.size()) + " entries", "one per input or none");
  if (!(t.input_fraction > 0.0)) throw InputError("tube.input_fraction", num(t.input_fraction), "must be > 0");
  if (t.disturbance.size() != nodes)
    throw InputError("tube.disturbance", std::to_string(t.disturbance.size()) + " nodes", "one disturbance box per node (" + std::to_string(nodes) + ")");
  for (std::size_t k = 0; k < t.disturbance.size(); ++k)
    if (t.disturbance[k].size() != n || !t.disturbance[k].allFinite() || (t.disturbance[k].array() < 0.0).any())
      throw InputError("tube.disturbance", "node " + std::to_string(k), "n finite half-widths >= 0");
}

}  // namespace

LmiSolution solveTubeGains(const std::vector<LmiNode>& nodes, const LmiOptions& o, const TubeLmiOptions& t,
                           SdpBackend& backend) {
  if (nodes.empty() || nodes.front().vertices.empty()) throw InputError("graph.nodes", "0", "the LMI needs a node with vertices");
  const int n = static_cast<int>(nodes.front().vertices.front().A.rows());
  const int m = static_cast<int>(nodes.front().vertices.front().B.cols());
  o.validate(n, m);
  validateTube(t, nodes.size(), n, m);
  std::map<int, int> pos;
  for (std::size_t k = 0; k < nodes.size(); ++k) pos[nodes[k].id] = static_cast<int>(k);
  const VectorXd tx = o.state_scale.size() ? o.state_scale : VectorXd::Ones(n);
  const VectorXd tu = o.input_scale.size() ? o.input_scale : VectorXd::Ones(m);
  const int ns = n * (n + 1) / 2;
  const std::size_t N = nodes.size();
  LmiSolution out;
  for (const auto& nd : nodes) out.ids.push_back(nd.id);
  auto fail = [&](const SdpSolution& s, const std::string& stage) {
    out.status = s.status;
    out.solver_status = stage + ": " + s.solver_status;
    out.solved_point = false;
    out.K.assign(N, MatrixXd::Constant(m, n, std::numeric_limits<double>::quiet_NaN()));
    out.P.assign(N, MatrixXd::Constant(n, n, std::numeric_limits<double>::quiet_NaN()));
    return out;
  };

  // Stage 1: ellipsoids and gains, scaled coordinates.
  SdpProblem p;
  const int s_var = p.addVariable(1.0);
  std::vector<int> E(N), Y(N);
  for (std::size_t k = 0; k < N; ++k) {
    E[k] = p.variableCount();
    for (int i = 0; i < ns; ++i) p.addVariable(0.0);
    Y[k] = p.variableCount();
    for (int i = 0; i < m * n; ++i) p.addVariable(0.0);
  }
  const double lam = t.contraction;
  // Normalise by the largest disturbance half-width σ (ℰ is RPI for W iff ℰ/σ is for W/σ), so the
  // S-procedure coefficients 1/w̄² stay near 1 for the solver.
  double sigma = 0.0;
  for (const VectorXd& d : t.disturbance) sigma = std::max(sigma, d.cwiseQuotient(tx).maxCoeff());
  if (!(sigma > 0.0)) sigma = 1.0;
  const VectorXd dx = t.state_error.cwiseQuotient(tx) / sigma;
  for (std::size_t k = 0; k < N; ++k) {
    const LmiNode& nd = nodes[k];
    const VectorXd w = t.disturbance[k].cwiseQuotient(tx) / sigma;
    std::vector<int> act;
    for (int i = 0; i < n; ++i)
      if (w[i] > 0.0) act.push_back(i);
    const int na = static_cast<int>(act.size());
    for (int jid : nd.successors) {
      if (!pos.count(jid)) throw InputError("nodes[" + std::to_string(nd.id) + "].successors", std::to_string(jid), "must be a node");
      const std::size_t j = static_cast<std::size_t>(pos.at(jid));
      for (const auto& vert : nd.vertices) {
        const MatrixXd As = tx.cwiseInverse().asDiagonal() * vert.A * tx.asDiagonal();
        const MatrixXd Bs = tx.cwiseInverse().asDiagonal() * vert.B * tu.asDiagonal();
        const int mu = p.variableCount();
        for (int i = 0; i < na; ++i) p.addVariable(0.0);
        const int b = p.addBlock(2 * n + na);
        const int r3 = n + na;
        for (int a = 0; a < n; ++a)
          for (int c = a; c < n; ++c) p.addCoefficient(E[k] + symIndex(n, a, c), b, a, c, lam);
        for (int i = 0; i < na; ++i) {
          const double wi = w[act[static_cast<std::size_t>(i)]];
          p.addCoefficient(mu + i, b, n + i, n + i, 1.0 / (wi * wi));
        }
        // (3,1): A E_k − B Y_k
        for (int i = 0; i < n; ++i)
          for (int l = 0; l < n; ++l) {
            for (int q = 0; q < n; ++q)
              if (As(i, q) != 0.0) p.addCoefficient(E[k] + symIndex(n, q, l), b, r3 + i, l, As(i, q));
            for (int r = 0; r < m; ++r)
              if (Bs(i, r) != 0.0) p.addCoefficient(Y[k] + r * n + l, b, r3 + i, l, -Bs(i, r));
          }
        for (int i = 0; i < na; ++i) p.addConstant(b, r3 + act[static_cast<std::size_t>(i)], n + i, 1.0);
        for (int a = 0; a < n; ++a)
          for (int c = a; c < n; ++c) p.addCoefficient(E[j] + symIndex(n, a, c), b, r3 + a, r3 + c, 1.0);
        for (int i = 0; i < 2 * n + na; ++i) p.addConstant(b, i, i, -o.epsilon);
        const int bm = p.addBlock(na + 1);  // μ ≥ 0, 1 − λ − Σ μ ≥ 0
        for (int i = 0; i < na; ++i) {
          p.addCoefficient(mu + i, bm, i, i, 1.0);
          p.addCoefficient(mu + i, bm, na, na, -1.0);
        }
        p.addConstant(bm, na, na, 1.0 - lam);
      }
    }
    const int bs = p.addBlock(n);  // s ΔX̃_i² − E_k,ii ≥ 0
    for (int i = 0; i < n; ++i) {
      p.addCoefficient(s_var, bs, i, i, dx[i] * dx[i]);
      p.addCoefficient(E[k] + symIndex(n, i, i), bs, i, i, -1.0);
    }
    if (t.input_error.size() == m) {  // [ (f ΔU_r)²  Ỹ_r ; Ỹ_rᵀ  Ẽ_k ] ⪰ 0
      for (int r = 0; r < m; ++r) {
        const double ur = t.input_fraction * std::abs(t.input_error[r]) / tu[r] / sigma;
        const int bu = p.addBlock(n + 1);
        p.addConstant(bu, 0, 0, ur * ur);
        for (int l = 0; l < n; ++l) p.addCoefficient(Y[k] + r * n + l, bu, 0, 1 + l, 1.0);
        for (int a = 0; a < n; ++a)
          for (int c = a; c < n; ++c) p.addCoefficient(E[k] + symIndex(n, a, c), bu, 1 + a, 1 + c, 1.0);
      }
    }
  }
  // The size of both stages' SDPs (the report's "SDP:" line); stage 2 adds its own below.
  out.size.nodes = static_cast<int>(N);
  out.size.blocks = p.blockCount();
  out.size.variables = p.variableCount();
  out.size.dimension = p.matrixDimension();
  out.size.largest_component_variables = p.variableCount();
  const SdpSolution s1 = backend.solve(p, o.sdp);
  out.solver = backend.name();
  out.iterations = s1.iterations;
  out.seconds = s1.seconds;
  if (s1.y.size() != p.variableCount() || s1.status == SdpStatus::kInvalid || s1.status == SdpStatus::kUnbounded ||
      s1.status == SdpStatus::kInfeasible)
    return fail(s1, "tube stage");
  out.tube_scale = s1.y[s_var];
  std::vector<MatrixXd> Ks(N);
  for (std::size_t k = 0; k < N; ++k) {
    MatrixXd Es(n, n), Ysol(m, n);
    for (int a = 0; a < n; ++a)
      for (int c = a; c < n; ++c) Es(a, c) = Es(c, a) = s1.y[E[k] + symIndex(n, a, c)];
    for (int r = 0; r < m; ++r)
      for (int l = 0; l < n; ++l) Ysol(r, l) = s1.y[Y[k] + r * n + l];
    Ks[k] = Es.transpose().fullPivLu().solve(Ysol.transpose()).transpose();  // Ỹ Ẽ⁻¹
    out.tube_E.push_back(sigma * sigma * (tx.asDiagonal() * Es * tx.asDiagonal()));
    out.K.push_back(tu.asDiagonal() * Ks[k] * tx.cwiseInverse().asDiagonal());
  }

  // Stage 2: P̃_k − Φ̃ᵀ P̃_j Φ̃ ⪰ L̃_k + K̃ᵀ R̃_k K̃ + ε I, P̃_k ⪰ ε I; minimise Σ tr P̃_k.
  SdpProblem q;
  std::vector<int> P(N);
  for (std::size_t k = 0; k < N; ++k) {
    P[k] = q.variableCount();
    for (int a = 0; a < n; ++a)
      for (int c = a; c < n; ++c) q.addVariable(a == c ? 1.0 : 0.0);
  }
  for (std::size_t k = 0; k < N; ++k) {
    const LmiNode& nd = nodes[k];
    const MatrixXd Ls = tx.asDiagonal() * nd.L * tx.asDiagonal();
    const MatrixXd Rs = tu.asDiagonal() * nd.R * tu.asDiagonal();
    const MatrixXd C = Ls + Ks[k].transpose() * Rs * Ks[k];
    // Strictness well above the solver's accuracy: the minimal-trace point sits on the boundary,
    // and the certificate of (9) is recomputed in double from the returned P.
    const double eps2 = std::max(o.epsilon, 1e-4 * (1.0 + C.norm()));
    for (int jid : nd.successors) {
      const std::size_t j = static_cast<std::size_t>(pos.at(jid));
      for (const auto& vert : nd.vertices) {
        const MatrixXd As = tx.cwiseInverse().asDiagonal() * vert.A * tx.asDiagonal();
        const MatrixXd Bs = tx.cwiseInverse().asDiagonal() * vert.B * tu.asDiagonal();
        const MatrixXd Phi = As - Bs * Ks[k];
        const int b = q.addBlock(n);
        for (int a = 0; a < n; ++a)
          for (int c = a; c < n; ++c) {
            q.addCoefficient(P[k] + symIndex(n, a, c), b, a, c, 1.0);
            // −Φᵀ S_ac Φ, S_ac the symmetric unit of entry (a, c)
            MatrixXd S = MatrixXd::Zero(n, n);
            S(a, c) = 1.0;
            S(c, a) = 1.0;
            const MatrixXd T = Phi.transpose() * S * Phi;
            for (int r = 0; r < n; ++r)
              for (int cc = r; cc < n; ++cc)
                if (T(r, cc) != 0.0) q.addCoefficient(P[j] + symIndex(n, a, c), b, r, cc, -T(r, cc));
          }
        for (int r = 0; r < n; ++r)
          for (int cc = r; cc < n; ++cc) q.addConstant(b, r, cc, -C(r, cc) - (r == cc ? eps2 : 0.0));
      }
    }
    const int bp = q.addBlock(n);
    for (int a = 0; a < n; ++a) {
      for (int c = a; c < n; ++c) q.addCoefficient(P[k] + symIndex(n, a, c), bp, a, c, 1.0);
      q.addConstant(bp, a, a, -o.epsilon);
    }
  }
  // Stage 2's decrease blocks are the (k, j, vertex) blocks of (9) for these gains (n × n each).
  out.size.lmi_blocks = 0;
  for (const LmiNode& nd : nodes) out.size.lmi_blocks += static_cast<int>(nd.successors.size() * nd.vertices.size());
  out.size.lmi_block_size = n;
  out.size.blocks += q.blockCount();
  out.size.variables += q.variableCount();
  out.size.dimension += q.matrixDimension();
  out.size.largest_component_variables = std::max(out.size.largest_component_variables, q.variableCount());
  const SdpSolution s2 = backend.solve(q, o.sdp);
  out.iterations += s2.iterations;
  out.seconds += s2.seconds;
  out.status = s2.status;
  out.solver_status = "tube stage: " + s1.solver_status + "; decrease stage: " + s2.solver_status;
  out.objective = s2.dual_objective;
  if (s2.y.size() != q.variableCount() || s2.status == SdpStatus::kInvalid || s2.status == SdpStatus::kUnbounded) {
    out.P.assign(N, MatrixXd::Constant(n, n, std::numeric_limits<double>::quiet_NaN()));
    out.solved_point = false;
    return out;
  }
  for (std::size_t k = 0; k < N; ++k) {
    MatrixXd Ps(n, n);
    for (int a = 0; a < n; ++a)
      for (int c = a; c < n; ++c) Ps(a, c) = Ps(c, a) = s2.y[P[k] + symIndex(n, a, c)];
    out.P.push_back(tx.cwiseInverse().asDiagonal() * Ps * tx.cwiseInverse().asDiagonal());
  }
  out.solved_point = true;
  return out;
}

}  // namespace tubewalk::design
