#include "tubewalk/design/lmi.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>
#include <thread>

#include "tubewalk/core/budget.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/design/certificate.hpp"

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

namespace {

/// Validated data shared by the two builders: sizes, node positions, scales, weight roots.
struct Prepared {
  int n = 0, m = 0;
  std::map<int, int> pos;
  VectorXd tx, tu;
  std::vector<MatrixXd> Lh, Rh;
};

Prepared prepare(const std::vector<LmiNode>& nodes, const LmiOptions& o) {
  if (nodes.empty()) throw InputError("graph.nodes", "0 nodes", "the LMI needs at least one node");
  if (nodes.front().vertices.empty())
    throw InputError("nodes[" + std::to_string(nodes.front().id) + "].vertices", "0", "must have at least one vertex");
  Prepared pr;
  const int n = pr.n = static_cast<int>(nodes.front().vertices.front().A.rows());
  const int m = pr.m = static_cast<int>(nodes.front().vertices.front().B.cols());
  o.validate(n, m);
  std::map<int, int>& pos = pr.pos;
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    if (!pos.emplace(nodes[k].id, static_cast<int>(k)).second)
      throw InputError("nodes", std::to_string(nodes[k].id), "node ids must be unique");
  }
  pr.tx = o.state_scale.size() ? o.state_scale : VectorXd::Ones(n);
  pr.tu = o.input_scale.size() ? o.input_scale : VectorXd::Ones(m);
  const VectorXd& tx = pr.tx;
  const VectorXd& tu = pr.tu;

  // Scaled weights and their square roots.
  std::vector<MatrixXd>& Lh = pr.Lh;
  std::vector<MatrixXd>& Rh = pr.Rh;
  Lh.resize(nodes.size());
  Rh.resize(nodes.size());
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
  return pr;
}

}  // namespace

SdpProblem buildLmiSdp(const std::vector<LmiNode>& nodes, const LmiOptions& o, LmiSize* size_out) {
  const Prepared pr = prepare(nodes, o);
  const int n = pr.n, m = pr.m;
  const std::map<int, int>& pos = pr.pos;
  const VectorXd& tx = pr.tx;
  const VectorXd& tu = pr.tu;
  const std::vector<MatrixXd>& Lh = pr.Lh;
  const std::vector<MatrixXd>& Rh = pr.Rh;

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
    size_out->lmi_block_size = 3 * n + m;
    size_out->blocks = p.blockCount();
    size_out->variables = p.variableCount();
    size_out->dimension = p.matrixDimension();
  }
  return p;
}

StructuredSdp buildLmiStructured(const std::vector<LmiNode>& nodes, const LmiOptions& o, LmiSize* size_out,
                                 double sv) {
  if (!(sv > 0.0 && std::isfinite(sv))) throw std::invalid_argument("buildLmiStructured: variable scale must be > 0");
  const double rs = std::sqrt(sv);
  if (o.common_q || o.objective != LmiObjective::kTrace)
    throw std::invalid_argument("buildLmiStructured: node-wise Q_k and the trace objective only");
  const Prepared pr = prepare(nodes, o);
  const int n = pr.n, m = pr.m;
  const int ns = n * (n + 1) / 2;
  const int per_node = n * n + m * n + 2 * ns;  // G, Y, Q, Z as in buildLmiSdp
  StructuredSdp p;
  const int nv = per_node * static_cast<int>(nodes.size());
  p.c = VectorXd::Zero(nv);
  for (std::size_t k = 0; k <= nodes.size(); ++k) p.group_start.push_back(per_node * static_cast<int>(k));
  auto G = [&](int k, int r, int c) { return per_node * k + r * n + c; };
  auto Y = [&](int k, int r, int c) { return per_node * k + n * n + r * n + c; };
  auto Q = [&](int k, int a, int c) { return per_node * k + n * n + m * n + sym(n, a, c); };
  auto Z = [&](int k, int a, int c) { return per_node * k + n * n + m * n + ns + sym(n, a, c); };
  for (int k = 0; k < static_cast<int>(nodes.size()); ++k)
    for (int a = 0; a < n; ++a) p.c[Z(k, a, a)] = 1.0;
  using Term = StructuredSdp::Term;
  const int s = 3 * n + m;
  int lmi_blocks = 0;
  for (int k = 0; k < static_cast<int>(nodes.size()); ++k) {
    const auto& nd = nodes[static_cast<std::size_t>(k)];
    for (int jid : nd.successors) {
      const int j = pr.pos.at(jid);
      for (const auto& vert : nd.vertices) {
        const MatrixXd As = pr.tx.cwiseInverse().asDiagonal() * vert.A * pr.tx.asDiagonal();
        const MatrixXd Bs = pr.tx.cwiseInverse().asDiagonal() * vert.B * pr.tu.asDiagonal();
        StructuredSdp::Block b;
        // Basis: e_0 … e_{2n−1}; u_q = [e_q; As e_q; L^½ e_q; 0] (G's left factors);
        // w_r = [0; −Bs e_r; 0; R^½ e_r] (Y's). G(q, l) → sym(u_q e_lᵀ), Y(r, l) → sym(w_r e_lᵀ).
        // Scaled (variable_scale sv): the block D F D with D = diag(√sv I_2n, I_{n+m}) in the
        // variables G' = sv G, Y' = sv Y, Q' = sv Q (a congruence: the same feasible set).
        b.basis = MatrixXd::Zero(s, 3 * n + m);
        for (int i = 0; i < 2 * n; ++i) b.basis(i, i) = rs;
        for (int q = 0; q < n; ++q) {
          b.basis(q, 2 * n + q) = rs;
          b.basis.block(n, 2 * n + q, n, 1) = rs * As.col(q);
          b.basis.block(2 * n, 2 * n + q, n, 1) = pr.Lh[static_cast<std::size_t>(k)].col(q);
        }
        for (int r = 0; r < m; ++r) {
          b.basis.block(n, 3 * n + r, n, 1) = -rs * Bs.col(r);
          b.basis.block(3 * n, 3 * n + r, m, 1) = pr.Rh[static_cast<std::size_t>(k)].col(r);
        }
        b.constant = MatrixXd::Zero(s, s);
        for (int i = 0; i < 2 * n; ++i) b.constant(i, i) = -o.epsilon * sv;
        for (int i = 2 * n; i < s; ++i) b.constant(i, i) = o.gamma - o.epsilon;
        const double is = 1.0 / sv;
        for (int q = 0; q < n; ++q)
          for (int l = 0; l < n; ++l) b.terms.push_back(Term{G(k, q, l), 2 * n + q, l, is});
        for (int r = 0; r < m; ++r)
          for (int l = 0; l < n; ++l) b.terms.push_back(Term{Y(k, r, l), 3 * n + r, l, is});
        for (int a = 0; a < n; ++a)
          for (int c = a; c < n; ++c) b.terms.push_back(Term{Q(k, a, c), a, c, (a == c ? -0.5 : -1.0) * is});
        for (int a = 0; a < n; ++a)
          for (int c = a; c < n; ++c) b.terms.push_back(Term{Q(j, a, c), n + a, n + c, (a == c ? 0.5 : 1.0) * is});
        p.blocks.push_back(std::move(b));
        ++lmi_blocks;
      }
    }
  }
  for (int k = 0; k < static_cast<int>(nodes.size()); ++k) {
    StructuredSdp::Block bq;  // Q_k ⪰ εI (scaled: Q' ⪰ sv ε I)
    bq.basis = MatrixXd::Identity(n, n);
    bq.constant = -o.epsilon * sv * MatrixXd::Identity(n, n);
    for (int a = 0; a < n; ++a)
      for (int c = a; c < n; ++c) bq.terms.push_back(Term{Q(k, a, c), a, c, a == c ? 0.5 : 1.0});
    p.blocks.push_back(std::move(bq));
    StructuredSdp::Block bs;  // [Z_k I; I Q_k] ⪰ 0 (scaled: [Z' I; I Q'] with Z' = Z / sv)
    bs.basis = MatrixXd::Identity(2 * n, 2 * n);
    bs.constant = MatrixXd::Zero(2 * n, 2 * n);
    for (int a = 0; a < n; ++a) bs.constant(a, n + a) = bs.constant(n + a, a) = 1.0;
    for (int a = 0; a < n; ++a)
      for (int c = a; c < n; ++c) {
        bs.terms.push_back(Term{Z(k, a, c), a, c, a == c ? 0.5 : 1.0});
        bs.terms.push_back(Term{Q(k, a, c), n + a, n + c, a == c ? 0.5 : 1.0});
      }
    p.blocks.push_back(std::move(bs));
  }
  if (size_out) {
    size_out->nodes = static_cast<int>(nodes.size());
    size_out->lmi_blocks = lmi_blocks;
    size_out->lmi_block_size = 3 * n + m;
    size_out->blocks = static_cast<int>(p.blocks.size());
    size_out->variables = nv;
    size_out->dimension = 0;
    for (const auto& b : p.blocks) size_out->dimension += b.basis.rows();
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

/// Whether an SDP of `count` nodes goes to the sparse method (LmiSolverPath).
bool usesSparse(const LmiOptions& o, int n, int m, std::size_t count) {
  if (o.common_q || o.objective != LmiObjective::kTrace) return false;
  if (o.path == LmiSolverPath::kSparse) return true;
  if (o.path != LmiSolverPath::kAuto) return false;
  const long long per_node = static_cast<long long>(n) * n + static_cast<long long>(m) * n + static_cast<long long>(n) * (n + 1);
  return per_node * static_cast<long long>(count) > static_cast<long long>(o.sparse_min_variables);
}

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
      (void)prepare(nodes, o);  // validates the whole input (throws InputError)
      const auto t0 = std::chrono::steady_clock::now();
      std::vector<LmiSolution> part(comps.size());
      auto solveOne = [&](std::size_t c, LmiSolverPath path) {
        std::vector<LmiNode> sub;
        for (std::size_t k : comps[c]) sub.push_back(nodes[k]);
        LmiOptions oc = o;
        oc.path = path;
        oc.sdp.label = (o.sdp.label.empty() ? std::string("LMI") : o.sdp.label) + " component " +
                       std::to_string(c + 1) + "/" + std::to_string(comps.size());
        part[c] = solveLmiJoint(sub, oc, backend);
      };
      // Components on the sparse method (thread-safe) run concurrently, and all of them when the
      // backend is thread-safe; the rest one after another. A sparse component of the automatic
      // path that returns no point with F(y) ⪰ 0 is solved again by the backend afterwards.
      const int n = static_cast<int>(nodes.front().vertices.front().A.rows());
      const int m = static_cast<int>(nodes.front().vertices.front().B.cols());
      std::vector<bool> sparse(comps.size());
      std::vector<std::size_t> concurrent, serial;
      for (std::size_t c = 0; c < comps.size(); ++c) {
        sparse[c] = usesSparse(o, n, m, comps[c].size());
        (backend.threadSafe() || sparse[c] ? concurrent : serial).push_back(c);
      }
      {
        // Plain threads (the process's default 8 MB stack).
        const std::size_t width = std::max<std::size_t>(1, std::thread::hardware_concurrency());
        std::atomic<std::size_t> next{0};
        std::vector<std::thread> pool;
        std::vector<std::exception_ptr> errors(comps.size());
        for (std::size_t t = 0; t < std::min(width, concurrent.size()); ++t)
          pool.emplace_back([&] {
            for (std::size_t i = next++; i < concurrent.size(); i = next++) {
              const std::size_t c = concurrent[i];
              try {
                solveOne(c, sparse[c] ? LmiSolverPath::kSparse : o.path);
              } catch (...) {
                errors[c] = std::current_exception();
              }
            }
          });
        for (auto& th : pool) th.join();
        for (const auto& e : errors)
          if (e) std::rethrow_exception(e);
      }
      for (std::size_t c : concurrent)
        if (sparse[c] && o.path == LmiSolverPath::kAuto && !core::budgetExpired() &&
            !(part[c].solved_point && part[c].min_block_eigenvalue >= -0.5 * o.epsilon)) {
          const std::string note = " (after " + part[c].solver_status + ", min block eigenvalue " +
                                   num(part[c].min_block_eigenvalue) + ")";
          solveOne(c, LmiSolverPath::kBackend);
          part[c].solver_status += note;
        }
      for (std::size_t c : serial) solveOne(c, o.path);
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
        out.size.lmi_block_size = s.size.lmi_block_size;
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
      out.solver.clear();
      for (const auto& s : part)
        if (out.solver.find(s.solver) == std::string::npos) out.solver += (out.solver.empty() ? "" : " + ") + s.solver;
      if (same_status) {
        out.solver_status = part[0].solver_status;
      } else {
        for (std::size_t c = 0; c < comps.size(); ++c)
          out.solver_status += (c ? "; " : "") + std::string("component ") + std::to_string(c + 1) + ": " +
                               part[c].solver_status;
      }
      for (const auto& nd : nodes) out.ids.push_back(nd.id);
      if (!out.solved_point) {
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
  const int n = static_cast<int>(nodes.front().vertices.front().A.rows());
  const int m = static_cast<int>(nodes.front().vertices.front().B.cols());
  const VectorXd tx = o.state_scale.size() ? o.state_scale : VectorXd::Ones(n);
  const VectorXd tu = o.input_scale.size() ? o.input_scale : VectorXd::Ones(m);

  // Solver path (decision 125): the sparse-Schur method for big SDPs of the separable form.
  bool sparse = usesSparse(o, n, m, nodes.size());
  SdpProblem prob;
  StructuredSdp sprob;
  SdpSolution s;
  double lmin = std::numeric_limits<double>::infinity();  // min block eigenvalue of F(y)
  bool have_lmin = false;
  std::string note;
  if (sparse) {
    // Balance the blocks: variable scale = geometric mean of the eigenvalues of node 0's LQR
    // penalty at its first vertex (scaled coordinates), 1 when that has none.
    double sv = 1.0;
    {
      const Prepared pr = prepare(nodes, o);
      const auto& v0 = nodes.front().vertices.front();
      const MatrixXd As = pr.tx.cwiseInverse().asDiagonal() * v0.A * pr.tx.asDiagonal();
      const MatrixXd Bs = pr.tx.cwiseInverse().asDiagonal() * v0.B * pr.tu.asDiagonal();
      MatrixXd Pd, Kd;
      const MatrixXd Ls = pr.Lh.front() * pr.Lh.front() + 1e-9 * MatrixXd::Identity(n, n);
      const MatrixXd Rs = pr.Rh.front() * pr.Rh.front();
      if (solveDare(As, Bs, Ls, Rs, Pd, Kd)) {
        const Eigen::SelfAdjointEigenSolver<MatrixXd> es(0.5 * (Pd + Pd.transpose()), Eigen::EigenvaluesOnly);
        if (es.eigenvalues().minCoeff() > 0.0) sv = std::exp(es.eigenvalues().array().log().mean());
      }
      if (!(sv > 1e-8 && sv < 1e8)) sv = 1.0;
    }
    {
      const StructuredSdp scaled = buildLmiStructured(nodes, o, nullptr, sv);
      s = solveStructuredSdp(scaled, o.sdp);
    }
    const int ns = n * (n + 1) / 2, gyq = n * n + m * n + ns, per_node = gyq + ns;
    for (Index i = 0; i < s.y.size(); ++i) s.y[i] = (i % per_node < gyq) ? s.y[i] / sv : s.y[i] * sv;
    s.primal_objective *= sv;
    s.dual_objective *= sv;
    sprob = buildLmiStructured(nodes, o, &out.size);
    out.solver = "sparse-ipm";
    if (s.status != SdpStatus::kInvalid && s.y.size() == sprob.variableCount()) {
      for (int b = 0; b < static_cast<int>(sprob.blocks.size()); ++b) {
        const Eigen::SelfAdjointEigenSolver<MatrixXd> es(sprob.evaluateBlock(b, s.y), Eigen::EigenvaluesOnly);
        lmin = std::min(lmin, es.eigenvalues().minCoeff());
      }
      have_lmin = true;
    }
    if (o.path == LmiSolverPath::kAuto && !(have_lmin && lmin >= -0.5 * o.epsilon) && !core::budgetExpired()) {
      note = " (after " + s.solver_status + ", min block eigenvalue " + num(lmin) + ")";
      sparse = false;
      have_lmin = false;
      lmin = std::numeric_limits<double>::infinity();
    }
  }
  if (!sparse) {
    prob = buildLmiSdp(nodes, o, &out.size);
    s = backend.solve(prob, o.sdp);
    out.solver = backend.name();
  }
  const int variable_count = sparse ? sprob.variableCount() : prob.variableCount();
  out.status = s.status;
  out.solver_status = s.solver_status + note;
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
  out.solved_point = s.status != SdpStatus::kInvalid && s.status != SdpStatus::kUnbounded && s.y.size() == variable_count;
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
    Ps = (0.5 * (Ps + Ps.transpose())).eval();  // eval: Ps is read transposed while it is written (Eigen aliasing)
    trace_p += Ps.trace();
    out.K.push_back(tu.asDiagonal() * Ks * tx.cwiseInverse().asDiagonal());
    out.P.push_back(tx.cwiseInverse().asDiagonal() * Ps * tx.cwiseInverse().asDiagonal());
  }
  if (out.solved_point) {
    if (trace && !o.common_q) out.objective = trace_p;
    else if (trace) out.objective = trace_p / static_cast<double>(nodes.size());  // one shared Q: Σ tr Z counts it once
    if (!have_lmin) {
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
      for (const MatrixXd& M : F) {
        const Eigen::SelfAdjointEigenSolver<MatrixXd> es(M, Eigen::EigenvaluesOnly);
        lmin = std::min(lmin, es.eigenvalues().minCoeff());
      }
    }
    out.min_block_eigenvalue = lmin;
  }
  out.size.largest_component_variables = out.size.variables;
  return out;
}

}  // namespace

}  // namespace tubewalk::design
