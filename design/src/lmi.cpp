#include "tubewalk/design/lmi.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>
#include <thread>

#include "tubewalk/core/error.hpp"

namespace tubewalk::design {
namespace {

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

/// Variable indices of one node's unknowns.
struct NodeVars {
  int G = -1, Y = -1, Q = -1, Z = -1;
};

/// Index of the (a, b) entry (a ≤ b) of an n×n symmetric unknown stored row-wise upper triangle.
int sym(int n, int a, int b) {
  if (a > b) std::swap(a, b);
  return a * n - a * (a - 1) / 2 + (b - a);
}

int allocate(SdpProblem& p, int count, double cost = 0.0) {
  const int first = p.variableCount();
  for (int i = 0; i < count; ++i) p.addVariable(cost);
  return first;
}

}  // namespace

MatrixXd symmetricSqrt(const MatrixXd& M) {
  const MatrixXd S = 0.5 * (M + M.transpose());
  Eigen::SelfAdjointEigenSolver<MatrixXd> es(S);
  VectorXd ev = es.eigenvalues();
  double scale = 1.0;
  for (Index i = 0; i < ev.size(); ++i) scale = std::max(scale, std::abs(ev[i]));
  for (Index i = 0; i < ev.size(); ++i) {
    if (ev[i] < -1e-12 * scale) throw std::invalid_argument("symmetricSqrt: matrix is not positive semidefinite");
    ev[i] = std::sqrt(std::max(0.0, ev[i]));
  }
  return es.eigenvectors() * ev.asDiagonal() * es.eigenvectors().transpose();
}

void LmiOptions::validate(int n, int m) const {
  if (!(epsilon > 0.0 && epsilon < 1.0)) throw InputError("design.epsilon", num(epsilon), "must be in (0, 1)");
  if (!(gamma > 0.0 && gamma <= 1.0)) throw InputError("design.gamma", num(gamma), "must be in (0, 1]");
  if (state_scale.size() != 0) {
    if (state_scale.size() != n)
      throw InputError("design.state_scale", std::to_string(state_scale.size()) + " entries",
                       "must have one entry per state (" + std::to_string(n) + ")");
    for (Index i = 0; i < n; ++i)
      if (!(state_scale[i] > 0.0 && std::isfinite(state_scale[i])))
        throw InputError("design.state_scale[" + std::to_string(i) + "]", num(state_scale[i]), "must be finite and > 0");
  }
  if (input_scale.size() != 0) {
    if (input_scale.size() != m)
      throw InputError("design.input_scale", std::to_string(input_scale.size()) + " entries",
                       "must have one entry per input (" + std::to_string(m) + ")");
    for (Index i = 0; i < m; ++i)
      if (!(input_scale[i] > 0.0 && std::isfinite(input_scale[i])))
        throw InputError("design.input_scale[" + std::to_string(i) + "]", num(input_scale[i]), "must be finite and > 0");
  }
  sdp.validate();
}

SdpProblem buildLmiSdp(const std::vector<LmiNode>& nodes, const LmiOptions& o, LmiSize* size_out) {
  if (nodes.empty()) throw InputError("graph.nodes", "0 nodes", "the LMI needs at least one node");
  if (nodes.front().vertices.empty())
    throw InputError("nodes[" + std::to_string(nodes.front().id) + "].vertices", "0", "must have at least one vertex");
  const int n = static_cast<int>(nodes.front().vertices.front().A.rows());
  const int m = static_cast<int>(nodes.front().vertices.front().B.cols());
  o.validate(n, m);
  std::map<int, int> pos;
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    if (!pos.emplace(nodes[k].id, static_cast<int>(k)).second)
      throw InputError("nodes", std::to_string(nodes[k].id), "node ids must be unique");
  }
  const VectorXd tx = o.state_scale.size() ? o.state_scale : VectorXd::Ones(n);
  const VectorXd tu = o.input_scale.size() ? o.input_scale : VectorXd::Ones(m);

  // Scaled weights and their square roots.
  std::vector<MatrixXd> Lh(nodes.size()), Rh(nodes.size());
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    const auto& nd = nodes[k];
    const std::string f = "nodes[" + std::to_string(nd.id) + "]";
    if (nd.vertices.empty()) throw InputError(f + ".vertices", "0", "must have at least one vertex");
    for (const auto& v : nd.vertices)
      if (v.A.rows() != n || v.A.cols() != n || v.B.rows() != n || v.B.cols() != m)
        throw InputError(f + ".vertices", "size", "every vertex must have A n×n and B n×m");
    if (nd.L.rows() != n || nd.L.cols() != n) throw InputError(f + ".L", "size", "must be n×n");
    if (nd.R.rows() != m || nd.R.cols() != m) throw InputError(f + ".R", "size", "must be m×m");
    if (nd.successors.empty()) throw InputError(f + ".successors", "none", "every node needs at least one successor");
    for (int j : nd.successors)
      if (!pos.count(j)) throw InputError(f + ".successors", std::to_string(j), "must be a node of the LMI");
    const MatrixXd Ls = tx.asDiagonal() * nd.L * tx.asDiagonal();
    const MatrixXd Rs = tu.asDiagonal() * nd.R * tu.asDiagonal();
    try {
      Lh[k] = symmetricSqrt(Ls);
      Rh[k] = symmetricSqrt(Rs);
    } catch (const std::invalid_argument&) {
      throw InputError(f + ".L/R", "not PSD", "stage weights must be symmetric positive semidefinite");
    }
  }

  SdpProblem p;
  const int ns = n * (n + 1) / 2;
  const bool trace = o.objective == LmiObjective::kTrace;
  std::vector<NodeVars> vars(nodes.size());
  NodeVars shared;
  if (o.common_q) {
    shared.Q = allocate(p, ns);
    if (trace) {
      shared.Z = p.variableCount();
      for (int a = 0; a < n; ++a)
        for (int b = a; b < n; ++b) p.addVariable(a == b ? 1.0 : 0.0);
    }
  }
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    vars[k].G = allocate(p, n * n);
    vars[k].Y = allocate(p, m * n);
    if (o.common_q) {
      vars[k].Q = shared.Q;
      vars[k].Z = shared.Z;
    } else {
      vars[k].Q = allocate(p, ns);
      if (trace) {
        vars[k].Z = p.variableCount();
        for (int a = 0; a < n; ++a)
          for (int b = a; b < n; ++b) p.addVariable(a == b ? 1.0 : 0.0);
      }
    }
  }
  const int t_var = trace ? -1 : p.addVariable(-1.0);

  int lmi_blocks = 0;
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    const auto& nd = nodes[k];
    const NodeVars& v = vars[k];
    auto G = [&](int r, int c) { return v.G + r * n + c; };
    auto Y = [&](int r, int c) { return v.Y + r * n + c; };
    for (int jid : nd.successors) {
      const NodeVars& vj = vars[static_cast<std::size_t>(pos.at(jid))];
      for (const auto& vert : nd.vertices) {
        const MatrixXd As = tx.cwiseInverse().asDiagonal() * vert.A * tx.asDiagonal();
        const MatrixXd Bs = tx.cwiseInverse().asDiagonal() * vert.B * tu.asDiagonal();
        const int b = p.addBlock(3 * n + m);
        ++lmi_blocks;
        // (1,1): G + Gᵀ − Q_k
        for (int r = 0; r < n; ++r)
          for (int c = 0; c < n; ++c) p.addCoefficient(G(r, c), b, r, c, r == c ? 2.0 : 1.0);
        for (int a = 0; a < n; ++a)
          for (int c = a; c < n; ++c) p.addCoefficient(v.Q + sym(n, a, c), b, a, c, -1.0);
        // (2,1): A G − B Y
        for (int i = 0; i < n; ++i)
          for (int l = 0; l < n; ++l) {
            for (int q = 0; q < n; ++q) p.addCoefficient(G(q, l), b, n + i, l, As(i, q));
            for (int r = 0; r < m; ++r) p.addCoefficient(Y(r, l), b, n + i, l, -Bs(i, r));
          }
        // (2,2): Q_j
        for (int a = 0; a < n; ++a)
          for (int c = a; c < n; ++c) p.addCoefficient(vj.Q + sym(n, a, c), b, n + a, n + c, 1.0);
        // (3,1): L^½ G, (4,1): R^½ Y
        for (int i = 0; i < n; ++i)
          for (int l = 0; l < n; ++l)
            for (int q = 0; q < n; ++q) p.addCoefficient(G(q, l), b, 2 * n + i, l, Lh[k](i, q));
        for (int i = 0; i < m; ++i)
          for (int l = 0; l < n; ++l)
            for (int r = 0; r < m; ++r) p.addCoefficient(Y(r, l), b, 3 * n + i, l, Rh[k](i, r));
        // constants: γ I on (3,3), (4,4); −ε I everywhere
        for (int i = 0; i < 2 * n; ++i) p.addConstant(b, i, i, -o.epsilon);
        for (int i = 2 * n; i < 3 * n + m; ++i) p.addConstant(b, i, i, o.gamma - o.epsilon);
      }
    }
  }
  // Q ⪰ εI, Schur [Z I; I Q] ⪰ 0 or Q ⪰ tI, once per distinct Q.
  std::vector<NodeVars> distinct;
  if (o.common_q) {
    distinct.push_back(shared);
  } else {
    distinct = vars;
  }
  for (const auto& v : distinct) {
    const int bq = p.addBlock(n);
    for (int a = 0; a < n; ++a) {
      for (int c = a; c < n; ++c) p.addCoefficient(v.Q + sym(n, a, c), bq, a, c, 1.0);
      p.addConstant(bq, a, a, -o.epsilon);
    }
    if (trace) {
      const int bs = p.addBlock(2 * n);
      for (int a = 0; a < n; ++a) {
        for (int c = a; c < n; ++c) {
          p.addCoefficient(v.Z + sym(n, a, c), bs, a, c, 1.0);
          p.addCoefficient(v.Q + sym(n, a, c), bs, n + a, n + c, 1.0);
        }
        p.addConstant(bs, a, n + a, 1.0);
      }
    } else {
      const int bt = p.addBlock(n);
      for (int a = 0; a < n; ++a) {
        for (int c = a; c < n; ++c) p.addCoefficient(v.Q + sym(n, a, c), bt, a, c, 1.0);
        p.addCoefficient(t_var, bt, a, a, -1.0);
      }
    }
  }
  if (size_out) {
    size_out->nodes = static_cast<int>(nodes.size());
    size_out->lmi_blocks = lmi_blocks;
    size_out->blocks = p.blockCount();
    size_out->variables = p.variableCount();
    size_out->dimension = p.matrixDimension();
  }
  return p;
}

std::vector<std::vector<std::size_t>> lmiComponents(const std::vector<LmiNode>& nodes) {
  std::map<int, std::size_t> pos;
  for (std::size_t k = 0; k < nodes.size(); ++k) pos.emplace(nodes[k].id, k);
  std::vector<std::size_t> parent(nodes.size());
  std::iota(parent.begin(), parent.end(), std::size_t{0});
  auto root = [&parent](std::size_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  for (std::size_t k = 0; k < nodes.size(); ++k)
    for (int j : nodes[k].successors) {
      const auto it = pos.find(j);
      if (it == pos.end()) continue;  // buildLmiSdp reports it
      const std::size_t a = root(k), b = root(it->second);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  std::map<std::size_t, std::size_t> index;  // root -> component, in order of first node
  std::vector<std::vector<std::size_t>> out;
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    const std::size_t r = root(k);
    const auto [it, fresh] = index.emplace(r, out.size());
    if (fresh) out.emplace_back();
    out[it->second].push_back(k);
  }
  return out;
}

namespace {

/// Severity order for merging component statuses (the worst one wins).
int severity(SdpStatus s) {
  switch (s) {
    case SdpStatus::kOptimal: return 0;
    case SdpStatus::kInaccurate: return 1;
    case SdpStatus::kFailed: return 2;
    case SdpStatus::kInfeasible: return 3;
    case SdpStatus::kUnbounded: return 4;
    case SdpStatus::kInvalid: return 5;
  }
  return 5;
}

LmiSolution solveLmiJoint(const std::vector<LmiNode>& nodes, const LmiOptions& o, SdpBackend& backend);

}  // namespace

LmiSolution solveLmi(const std::vector<LmiNode>& nodes, const LmiOptions& o, SdpBackend& backend) {
  // Decomposition: with a node-wise Q_k and the trace objective, the SDP separates into the weakly
  // connected components of the graph (no block couples variables of two components and the
  // objective is a sum), so each component is an independent, smaller SDP: the dense Schur
  // complement CSDP factors per iteration shrinks from (Σ vars)² to Σ (component vars)². The
  // optimum is the same; the certificate is checked on the whole graph by the caller.
  if (o.decompose && !o.common_q && o.objective == LmiObjective::kTrace && !nodes.empty()) {
    const auto comps = lmiComponents(nodes);
    if (comps.size() > 1) {
      (void)buildLmiSdp(nodes, o, nullptr);  // validates the whole input (throws InputError)
      const auto t0 = std::chrono::steady_clock::now();
      std::vector<LmiSolution> part(comps.size());
      auto solveOne = [&](std::size_t c) {
        std::vector<LmiNode> sub;
        for (std::size_t k : comps[c]) sub.push_back(nodes[k]);
        LmiOptions oc = o;
        oc.sdp.label = (o.sdp.label.empty() ? std::string("LMI") : o.sdp.label) + " component " +
                       std::to_string(c + 1) + "/" + std::to_string(comps.size());
        part[c] = solveLmiJoint(sub, oc, backend);
      };
      if (backend.threadSafe()) {
        // Plain threads (the process's default 8 MB stack) for a backend that allows it.
        const std::size_t width = std::max<std::size_t>(1, std::thread::hardware_concurrency());
        std::atomic<std::size_t> next{0};
        std::vector<std::thread> pool;
        std::vector<std::exception_ptr> errors(comps.size());
        for (std::size_t t = 0; t < std::min(width, comps.size()); ++t)
          pool.emplace_back([&] {
            for (std::size_t c = next++; c < comps.size(); c = next++) {
              try {
                solveOne(c);
              } catch (...) {
                errors[c] = std::current_exception();
              }
            }
          });
        for (auto& th : pool) th.join();
        for (const auto& e : errors)
          if (e) std::rethrow_exception(e);
      } else {
        for (std::size_t c = 0; c < comps.size(); ++c) solveOne(c);
      }
      LmiSolution out;
      out.solver = backend.name();
      out.status = SdpStatus::kOptimal;
      out.solved_point = true;
      out.K.resize(nodes.size());
      out.P.resize(nodes.size());
      out.components = static_cast<int>(comps.size());
      bool same_status = true;
      for (std::size_t c = 0; c < comps.size(); ++c) {
        const LmiSolution& s = part[c];
        if (severity(s.status) > severity(out.status)) out.status = s.status;
        same_status = same_status && s.solver_status == part[0].solver_status;
        out.iterations = std::max(out.iterations, s.iterations);
        out.objective += s.objective;
        out.objective_solver += s.objective_solver;
        out.objective_dual_bound += s.objective_dual_bound;
        out.min_block_eigenvalue = c == 0 ? s.min_block_eigenvalue : std::min(out.min_block_eigenvalue, s.min_block_eigenvalue);
        out.solved_point = out.solved_point && s.solved_point;
        out.size.lmi_blocks += s.size.lmi_blocks;
        out.size.blocks += s.size.blocks;
        out.size.variables += s.size.variables;
        out.size.dimension += s.size.dimension;
        out.size.largest_component_variables = std::max(out.size.largest_component_variables, s.size.variables);
        for (std::size_t i = 0; i < comps[c].size(); ++i) {
          out.K[comps[c][i]] = s.K[i];
          out.P[comps[c][i]] = s.P[i];
        }
      }
      out.size.nodes = static_cast<int>(nodes.size());
      if (same_status) {
        out.solver_status = part[0].solver_status;
      } else {
        for (std::size_t c = 0; c < comps.size(); ++c)
          out.solver_status += (c ? "; " : "") + std::string("component ") + std::to_string(c + 1) + ": " +
                               part[c].solver_status;
      }
      for (const auto& nd : nodes) out.ids.push_back(nd.id);
      if (!out.solved_point) {
        const int n = static_cast<int>(nodes.front().vertices.front().A.rows());
        const int m = static_cast<int>(nodes.front().vertices.front().B.cols());
        for (std::size_t k = 0; k < nodes.size(); ++k) {
          out.K[k] = MatrixXd::Constant(m, n, std::numeric_limits<double>::quiet_NaN());
          out.P[k] = MatrixXd::Constant(n, n, std::numeric_limits<double>::quiet_NaN());
        }
      }
      out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      return out;
    }
  }
  return solveLmiJoint(nodes, o, backend);
}

namespace {

LmiSolution solveLmiJoint(const std::vector<LmiNode>& nodes, const LmiOptions& o, SdpBackend& backend) {
  LmiSolution out;
  const SdpProblem prob = buildLmiSdp(nodes, o, &out.size);
  const int n = static_cast<int>(nodes.front().vertices.front().A.rows());
  const int m = static_cast<int>(nodes.front().vertices.front().B.cols());
  const VectorXd tx = o.state_scale.size() ? o.state_scale : VectorXd::Ones(n);
  const VectorXd tu = o.input_scale.size() ? o.input_scale : VectorXd::Ones(m);

  const SdpSolution s = backend.solve(prob, o.sdp);
  out.status = s.status;
  out.solver = backend.name();
  out.solver_status = s.solver_status;
  out.iterations = s.iterations;
  out.seconds = s.seconds;
  out.objective = s.dual_objective;
  out.objective_solver = s.dual_objective;
  out.objective_dual_bound = s.primal_objective;
  double trace_p = 0.0;

  // Variable layout mirrors buildLmiSdp.
  const int ns = n * (n + 1) / 2;
  const bool trace = o.objective == LmiObjective::kTrace;
  int next = 0;
  int shared_q = -1;
  if (o.common_q) {
    shared_q = next;
    next += ns + (trace ? ns : 0);
  }
  out.solved_point = s.status != SdpStatus::kInvalid && s.status != SdpStatus::kUnbounded && s.y.size() == prob.variableCount();
  for (const auto& nd : nodes) {
    const int g0 = next;
    const int y0 = g0 + n * n;
    next = y0 + m * n;
    int q0 = shared_q;
    if (!o.common_q) {
      q0 = next;
      next += ns + (trace ? ns : 0);
    }
    out.ids.push_back(nd.id);
    if (!out.solved_point) {
      out.K.push_back(MatrixXd::Constant(m, n, std::numeric_limits<double>::quiet_NaN()));
      out.P.push_back(MatrixXd::Constant(n, n, std::numeric_limits<double>::quiet_NaN()));
      continue;
    }
    MatrixXd G(n, n), Y(m, n), Q(n, n);
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) G(r, c) = s.y[g0 + r * n + c];
    for (int r = 0; r < m; ++r)
      for (int c = 0; c < n; ++c) Y(r, c) = s.y[y0 + r * n + c];
    for (int a = 0; a < n; ++a)
      for (int c = a; c < n; ++c) Q(a, c) = Q(c, a) = s.y[q0 + sym(n, a, c)];
    const MatrixXd Ks = G.transpose().fullPivLu().solve(Y.transpose()).transpose();  // Y G⁻¹
    MatrixXd Ps = Q.fullPivLu().solve(MatrixXd::Identity(n, n));
    Ps = 0.5 * (Ps + Ps.transpose());
    trace_p += Ps.trace();
    out.K.push_back(tu.asDiagonal() * Ks * tx.cwiseInverse().asDiagonal());
    out.P.push_back(tx.cwiseInverse().asDiagonal() * Ps * tx.cwiseInverse().asDiagonal());
  }
  if (out.solved_point) {
    if (trace && !o.common_q) out.objective = trace_p;
    else if (trace) out.objective = trace_p / static_cast<double>(nodes.size());  // one shared Q: Σ tr Z counts it once
    // F(y) of every block in one pass over the entries (block by block would be quadratic in the size).
    std::vector<MatrixXd> F(static_cast<std::size_t>(prob.blockCount()));
    for (int b = 0; b < prob.blockCount(); ++b)
      F[static_cast<std::size_t>(b)] = MatrixXd::Zero(prob.block_sizes[static_cast<std::size_t>(b)],
                                                      prob.block_sizes[static_cast<std::size_t>(b)]);
    auto add = [&F](const SdpEntry& e, double scale) {
      MatrixXd& M = F[static_cast<std::size_t>(e.block)];
      M(e.row, e.col) += scale * e.value;
      if (e.row != e.col) M(e.col, e.row) += scale * e.value;
    };
    for (const auto& e : prob.constant) add(e, 1.0);
    for (int i = 0; i < prob.variableCount(); ++i)
      for (const auto& e : prob.coefficient[static_cast<std::size_t>(i)]) add(e, s.y[i]);
    double lmin = std::numeric_limits<double>::infinity();
    for (const MatrixXd& M : F) {
      const Eigen::SelfAdjointEigenSolver<MatrixXd> es(M, Eigen::EigenvaluesOnly);
      lmin = std::min(lmin, es.eigenvalues().minCoeff());
    }
    out.min_block_eigenvalue = lmin;
  }
  out.size.largest_component_variables = out.size.variables;
  return out;
}

}  // namespace

}  // namespace tubewalk::design
