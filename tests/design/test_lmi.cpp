// LMI (9) on CSDP against independent references: the DARE/LQR solution of a single node with one
// vertex and a self-loop, the certificate, and the SDP backend's silence and status handling.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdio>
#include <random>

#include "matrix_compare.hpp"
#include "tubewalk/core/crazyflie.hpp"
#include "tubewalk/core/discretization.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/design/certificate.hpp"
#include "tubewalk/design/lmi.hpp"
#include "tubewalk/design/sdp.hpp"

namespace tubewalk::design {
namespace {

constexpr double kDareRelTol = 1e-4;

LmiNode singleNode(const MatrixXd& A, const MatrixXd& B, const MatrixXd& L, const MatrixXd& R) {
  LmiNode nd;
  nd.id = 0;
  nd.vertices = {{A, B}};
  nd.successors = {0};
  nd.L = L;
  nd.R = R;
  return nd;
}

TEST(Dare, DoublingSatisfiesRiccatiEquation) {
  MatrixXd A(2, 2), B(2, 1);
  A << 1, 1, 0, 1;
  B << 0.5, 1;
  MatrixXd P, K;
  ASSERT_TRUE(solveDare(A, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1), P, K));
  const MatrixXd res = A.transpose() * P * A -
                       A.transpose() * P * B * (MatrixXd::Identity(1, 1) + B.transpose() * P * B).inverse() *
                           B.transpose() * P * A +
                       MatrixXd::Identity(2, 2) - P;
  EXPECT_LT(res.norm(), 1e-10 * P.norm());
}

// Single node, one vertex, self-loop: min tr P s.t. P − ΦᵀPΦ ⪰ L + KᵀRK is attained at the DARE
// solution with the LQR gain. The LMI margin ε perturbs P by O(ε‖P‖²), so ε is small here.
void expectDareMatch(const MatrixXd& A, const MatrixXd& B, const MatrixXd& L, const MatrixXd& R, const VectorXd& tu,
                     const std::string& what) {
  MatrixXd Pd, Kd;
  ASSERT_TRUE(solveDare(A, B, L, R, Pd, Kd)) << what;
  LmiOptions o;
  o.epsilon = 1e-9;
  o.sdp.tolerance = 1e-8;
  if (tu.size()) o.input_scale = tu;
  auto backend = makeCsdpBackend();
  const auto sol = solveLmi({singleNode(A, B, L, R)}, o, *backend);
  ASSERT_TRUE(sol.solved_point) << sol.solver_status;
  EXPECT_EQ(sol.status, SdpStatus::kOptimal) << what << " " << sol.solver_status;
  EXPECT_TRUE(test::matricesNear(sol.P[0], Pd, 1e-6 * Pd.norm(), kDareRelTol)) << what << " " << sol.solver_status;
  EXPECT_TRUE(test::matricesNear(sol.K[0], Kd, 1e-6 * Kd.norm(), kDareRelTol)) << what;
  EXPECT_GT(sol.iterations, 0);
}

TEST(Lmi, SingleVertexSelfLoopEqualsDareAndLqr) {
  std::mt19937 rng(7);
  std::normal_distribution<double> nd(0.0, 0.4);
  for (int trial = 0; trial < 2; ++trial) {
    const int n = 3 + trial, m = 1 + trial % 2;
    MatrixXd A = MatrixXd::Identity(n, n), B(n, m);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) A(i, j) += 0.5 * nd(rng);
      for (int j = 0; j < m; ++j) B(i, j) = nd(rng) + (i == j ? 1.0 : 0.0);
    }
    expectDareMatch(A, B, MatrixXd::Identity(n, n) * (1.0 + trial), MatrixXd::Identity(m, m) * 0.5, VectorXd(),
                    "random " + std::to_string(trial));
  }
}

TEST(Lmi, DroneHoverEqualsDareAndLqr) {
  auto model = std::make_shared<core::CrazyflieLongitudinal>();
  const core::DiscreteModel dm(model, core::Discretization{});
  VectorXd x = VectorXd::Zero(6), u(2);
  u << model->hoverThrust(), 0.0;
  MatrixXd A, B;
  dm.jacobians(x, u, A, B);
  VectorXd l(6), r(2);
  l << 10, 10, 1, 1, 1, 1;
  r << 100, 1;
  VectorXd tu(2);
  tu << model->hoverThrust(), 1.0;
  expectDareMatch(A, B, l.asDiagonal(), r.asDiagonal(), tu, "drone hover");
}

TEST(Lmi, ScalingDoesNotChangeThePhysicalSolution) {
  MatrixXd A(2, 2), B(2, 1);
  A << 1, 0.1, 0, 1;
  B << 0.005, 0.1;
  const MatrixXd L = MatrixXd::Identity(2, 2), R = 10 * MatrixXd::Identity(1, 1);
  MatrixXd Pd, Kd;
  ASSERT_TRUE(solveDare(A, B, L, R, Pd, Kd));
  LmiOptions o;
  o.epsilon = 1e-9;
  o.sdp.tolerance = 1e-8;
  o.state_scale = VectorXd::Constant(2, 2.0);
  o.input_scale = VectorXd::Constant(1, 0.5);
  auto backend = makeCsdpBackend();
  const auto sol = solveLmi({singleNode(A, B, L, R)}, o, *backend);
  ASSERT_TRUE(sol.solved_point);
  EXPECT_TRUE(test::matricesNear(sol.P[0], Pd, 1e-6 * Pd.norm(), kDareRelTol));
  EXPECT_TRUE(test::matricesNear(sol.K[0], Kd, 1e-6 * Kd.norm(), kDareRelTol));
}

TEST(Certificate, FailsOnPerturbedGain) {
  MatrixXd A(2, 2), B(2, 1);
  A << 1, 1, 0, 1;
  B << 0.5, 1;
  const MatrixXd L = MatrixXd::Identity(2, 2), R = MatrixXd::Identity(1, 1);
  std::vector<LmiNode> nodes = {singleNode(A, B, L, R)};
  nodes[0].vertices.push_back({A * 1.02, B * 0.97});
  auto backend = makeCsdpBackend();
  const auto sol = solveLmi(nodes, LmiOptions{}, *backend);
  const auto ok = checkCertificate(nodes, sol.K, sol.P);
  ASSERT_TRUE(ok.worst.holds);
  EXPECT_EQ(ok.checked, 2);
  std::vector<MatrixXd> K = sol.K;
  K[0](0, 0) += 0.5;
  const auto bad = checkCertificate(nodes, K, sol.P);
  EXPECT_FALSE(bad.worst.holds);
  EXPECT_LT(bad.worst.worst_margin, 0.0);
  EXPECT_EQ(bad.worst.node, 0);
}

TEST(Lmi, TwoNodeGraphCommonQAndMinEigenvalue) {
  MatrixXd A1(2, 2), A2(2, 2), B(2, 1);
  A1 << 1, 0.2, 0, 1;
  A2 << 1, 0.2, -0.1, 1.05;
  B << 0.02, 0.2;
  std::vector<LmiNode> nodes(2);
  nodes[0] = singleNode(A1, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1));
  nodes[0].successors = {0, 1};
  nodes[1] = singleNode(A2, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1));
  nodes[1].id = 1;
  nodes[1].successors = {0, 1};
  auto backend = makeCsdpBackend();
  for (bool common : {false, true})
    for (auto obj : {LmiObjective::kTrace, LmiObjective::kMinEigenvalue}) {
      LmiOptions o;
      o.common_q = common;
      o.objective = obj;
      const auto sol = solveLmi(nodes, o, *backend);
      const auto cert = checkCertificate(nodes, sol.K, sol.P);
      EXPECT_TRUE(cert.worst.holds) << common << " " << cert.worst.worst_margin << " " << sol.solver_status;
      EXPECT_EQ(cert.checked, 4);
      if (common) {
        EXPECT_TRUE(test::matricesNear(sol.P[0], sol.P[1], 1e-9 * sol.P[0].norm(), 1e-9));
      }
    }
}

TEST(Lmi, InfeasibleIsAStatusNotACrash) {
  // x⁺ = 2x with no input authority cannot decrease any P.
  MatrixXd A = 2.0 * MatrixXd::Identity(1, 1), B = MatrixXd::Zero(1, 1);
  auto backend = makeCsdpBackend();
  const auto sol = solveLmi({singleNode(A, B, MatrixXd::Identity(1, 1), MatrixXd::Identity(1, 1))}, LmiOptions{},
                            *backend);
  EXPECT_NE(sol.status, SdpStatus::kOptimal);
  if (sol.solved_point) {
    const auto cert = checkCertificate({singleNode(A, B, MatrixXd::Identity(1, 1), MatrixXd::Identity(1, 1))}, sol.K,
                                       sol.P);
    EXPECT_FALSE(cert.worst.holds);
  }
}

TEST(Sdp, CsdpPrintsNothingAndReadsNoParameterFile) {
  // A param.csdp in the working directory with maxiter=1 would make the solve fail if it were read.
  const char* path = "param.csdp";
  std::FILE* existing = std::fopen(path, "r");
  const bool had = existing != nullptr;
  if (existing) std::fclose(existing);
  if (!had) {
    std::FILE* f = std::fopen(path, "w");
    ASSERT_NE(f, nullptr);
    std::fputs("axtol=1.0e-8\natytol=1.0e-8\nobjtol=1.0e-8\npinftol=1.0e8\ndinftol=1.0e8\nmaxiter=1\n", f);
    std::fclose(f);
  }
  MatrixXd A(2, 2), B(2, 1);
  A << 1, 1, 0, 1;
  B << 0.5, 1;
  auto backend = makeCsdpBackend();
  testing::internal::CaptureStdout();
  const auto sol = solveLmi({singleNode(A, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1))}, LmiOptions{},
                            *backend);
  std::fflush(stdout);
  const std::string out = testing::internal::GetCapturedStdout();
  if (!had) std::remove(path);
  EXPECT_EQ(out, "");
  EXPECT_EQ(sol.status, SdpStatus::kOptimal) << sol.solver_status;
  EXPECT_GT(sol.iterations, 1);
}

TEST(Sdp, SmallKnownProblem) {
  // min y s.t. [y 1; 1 y] ⪰ 0 → y = 1.
  SdpProblem p;
  const int b = p.addBlock(2);
  const int y = p.addVariable(1.0);
  p.addCoefficient(y, b, 0, 0, 1.0);
  p.addCoefficient(y, b, 1, 1, 1.0);
  p.addConstant(b, 0, 1, 1.0);
  auto backend = makeCsdpBackend();
  const auto s = backend->solve(p, SdpOptions{});
  ASSERT_EQ(s.status, SdpStatus::kOptimal);
  EXPECT_NEAR(s.y[0], 1.0, 1e-6);
  const Eigen::SelfAdjointEigenSolver<MatrixXd> es(p.evaluateBlock(b, s.y));
  EXPECT_GT(es.eigenvalues().minCoeff(), -1e-7);
}

TEST(Lmi, BadOptionsGiveClearErrors) {
  MatrixXd A = MatrixXd::Identity(1, 1), B = MatrixXd::Identity(1, 1);
  const auto nodes = std::vector<LmiNode>{singleNode(A, B, MatrixXd::Identity(1, 1), MatrixXd::Identity(1, 1))};
  auto backend = makeCsdpBackend();
  auto expectError = [&](LmiOptions o, const std::string& field) {
    try {
      (void)solveLmi(nodes, o, *backend);
      ADD_FAILURE() << "no error for " << field;
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), field) << e.what();
      EXPECT_FALSE(e.rule().empty());
    }
  };
  LmiOptions o;
  o.epsilon = -1;
  expectError(o, "design.epsilon");
  o = {};
  o.gamma = 1.5;
  expectError(o, "design.gamma");
  o = {};
  o.state_scale = VectorXd::Constant(1, 0.0);
  expectError(o, "design.state_scale[0]");
  o = {};
  o.input_scale = VectorXd::Constant(2, 1.0);
  expectError(o, "design.input_scale");
  o = {};
  o.sdp.max_iterations = 0;
  expectError(o, "design.max_iterations");
  auto bad = nodes;
  bad[0].successors = {5};
  EXPECT_THROW((void)solveLmi(bad, LmiOptions{}, *backend), InputError);
}

// Three 2-state loops and one input matrix shared by the decomposition and sparse-path tests.
struct ThreeLoops {
  MatrixXd A1, A2, A3, B;
};
ThreeLoops threeLoops() {
  ThreeLoops t{MatrixXd(2, 2), MatrixXd(2, 2), MatrixXd(2, 2), MatrixXd(2, 1)};
  t.A1 << 1, 0.2, 0, 1;
  t.A2 << 1, 0.2, -0.1, 1.05;
  t.A3 << 1.02, 0.1, 0.05, 0.98;
  t.B << 0.02, 0.2;
  return t;
}

// Decomposition (LmiOptions::decompose): a graph of two disconnected parts is solved as two SDPs
// (in parallel); the objective and the terminal penalties equal those of the one joint SDP, and
// the certificate holds on the whole graph.
TEST(Lmi, DisconnectedComponentsSolveSeparatelyWithTheJointOptimum) {
  const auto [A1, A2, A3, B] = threeLoops();
  std::vector<LmiNode> nodes(4);
  nodes[0] = singleNode(A1, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1));
  nodes[0].id = 10;
  nodes[0].successors = {10, 12};
  nodes[1] = singleNode(A3, B, 2.0 * MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1));
  nodes[1].id = 11;
  nodes[1].successors = {11};
  nodes[2] = singleNode(A2, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1));
  nodes[2].id = 12;
  nodes[2].successors = {10, 12};
  nodes[2].vertices.push_back({A1, B});
  nodes[3] = singleNode(A1, B, MatrixXd::Identity(2, 2), 3.0 * MatrixXd::Identity(1, 1));
  nodes[3].id = 13;
  nodes[3].successors = {11, 13};
  const auto comps = lmiComponents(nodes);
  ASSERT_EQ(comps.size(), 2u);
  EXPECT_EQ(comps[0], (std::vector<std::size_t>{0, 2}));
  EXPECT_EQ(comps[1], (std::vector<std::size_t>{1, 3}));
  auto backend = makeCsdpBackend();
  LmiOptions joint;
  joint.decompose = false;
  const auto a = solveLmi(nodes, joint, *backend);
  const auto b = solveLmi(nodes, LmiOptions{}, *backend);
  EXPECT_EQ(a.components, 1);
  EXPECT_EQ(b.components, 2);
  ASSERT_EQ(a.status, SdpStatus::kOptimal) << a.solver_status;
  ASSERT_EQ(b.status, SdpStatus::kOptimal) << b.solver_status;
  EXPECT_EQ(b.size.variables, a.size.variables);
  EXPECT_EQ(b.size.lmi_blocks, a.size.lmi_blocks);
  EXPECT_LT(b.size.largest_component_variables, a.size.largest_component_variables);
  EXPECT_NEAR(b.objective, a.objective, 1e-6 * std::abs(a.objective));
  ASSERT_EQ(b.ids, a.ids);
  for (std::size_t k = 0; k < nodes.size(); ++k)
    EXPECT_TRUE(test::matricesNear(b.P[k], a.P[k], 1e-5 * a.P[k].norm(), 1e-4)) << "node " << nodes[k].id;
  EXPECT_TRUE(checkCertificate(nodes, b.K, b.P).worst.holds);
  EXPECT_TRUE(checkCertificate(nodes, a.K, a.P).worst.holds);
}

// Sparse path (decision 125). A 3-node chain with self-loops and several vertices per node (the
// structure of a ring's arc): node k meets N⁺(k) and N⁻(k) only.
std::vector<LmiNode> chainNodes() {
  const auto [A1, A2, A3, B] = threeLoops();
  std::vector<LmiNode> nodes(3);
  nodes[0] = singleNode(A1, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1));
  nodes[0].id = 5;
  nodes[0].successors = {5, 6};
  nodes[0].vertices.push_back({A2, B});
  nodes[1] = singleNode(A2, B, 2.0 * MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1));
  nodes[1].id = 6;
  nodes[1].successors = {5, 6, 7};
  nodes[1].vertices.push_back({A3, 1.1 * B});
  nodes[2] = singleNode(A3, B, MatrixXd::Identity(2, 2), 3.0 * MatrixXd::Identity(1, 1));
  nodes[2].id = 7;
  nodes[2].successors = {6, 7};
  return nodes;
}

// The structured form is the same SDP as the entry form: same blocks, same F(y) for any y.
TEST(LmiSparse, StructuredFormEqualsTheEntryForm) {
  const auto nodes = chainNodes();
  LmiOptions o;
  o.state_scale = (VectorXd(2) << 2.0, 0.5).finished();
  o.input_scale = VectorXd::Constant(1, 3.0);
  LmiSize a, b;
  const SdpProblem p = buildLmiSdp(nodes, o, &a);
  const StructuredSdp q = buildLmiStructured(nodes, o, &b);
  ASSERT_EQ(static_cast<int>(q.blocks.size()), p.blockCount());
  ASSERT_EQ(q.variableCount(), p.variableCount());
  EXPECT_EQ(a.lmi_blocks, b.lmi_blocks);
  EXPECT_EQ(a.dimension, b.dimension);
  EXPECT_TRUE(test::matricesNear(MatrixXd(q.c), MatrixXd(p.c), 0.0, 0.0));
  std::mt19937 rng(3);
  std::normal_distribution<double> nd(0.0, 1.0);
  VectorXd y(p.variableCount());
  for (Index i = 0; i < y.size(); ++i) y[i] = nd(rng);
  const SdpProblem r = q.toSdpProblem();
  for (int k = 0; k < p.blockCount(); ++k) {
    const MatrixXd Fp = p.evaluateBlock(k, y);
    EXPECT_TRUE(test::matricesNear(q.evaluateBlock(k, y), Fp, 1e-12 * (1.0 + Fp.norm()), 0.0)) << "block " << k;
    EXPECT_TRUE(test::matricesNear(r.evaluateBlock(k, y), Fp, 1e-12 * (1.0 + Fp.norm()), 0.0)) << "block " << k;
  }
  // The balanced form (variable scale sv): G, Y, Q times sv, Z over sv, every block a congruence
  // D F D of the original (D = diag(√sv I_2n, I_{n+m}) for LMI (9), √sv I for Q ⪰ εI,
  // diag(I/√sv, √sv I) for [Z I; I Q]).
  const double sv = 300.0;
  const StructuredSdp w = buildLmiStructured(nodes, o, nullptr, sv);
  const int n = 2, m = 1, ns = 3, gyq = n * n + m * n + ns, per_node = gyq + ns;
  VectorXd ys = y;
  for (Index i = 0; i < ys.size(); ++i) ys[i] = (i % per_node < gyq) ? y[i] * sv : y[i] / sv;
  for (int k = 0; k < p.blockCount(); ++k) {
    const int size = p.block_sizes[static_cast<std::size_t>(k)];
    VectorXd d = VectorXd::Ones(size);
    if (k < a.lmi_blocks) {
      d.head(2 * n).setConstant(std::sqrt(sv));
    } else if (size == n) {
      d.setConstant(std::sqrt(sv));
    } else {
      d.head(n).setConstant(1.0 / std::sqrt(sv));
      d.tail(n).setConstant(std::sqrt(sv));
    }
    const MatrixXd Fs = d.asDiagonal() * p.evaluateBlock(k, y) * d.asDiagonal();
    EXPECT_TRUE(test::matricesNear(w.evaluateBlock(k, ys), Fs, 1e-10 * (1.0 + Fs.norm()), 0.0)) << "scaled block " << k;
  }
}

// The sparse method reaches the backend's optimum and its point certifies on the whole graph.
TEST(LmiSparse, SparsePathCertifiesWithTheBackendOptimum) {
  const auto nodes = chainNodes();
  auto backend = makeCsdpBackend();
  LmiOptions ob, os;
  ob.path = LmiSolverPath::kBackend;
  os.path = LmiSolverPath::kSparse;
  const auto a = solveLmi(nodes, ob, *backend);
  const auto b = solveLmi(nodes, os, *backend);
  EXPECT_EQ(a.solver, "csdp");
  EXPECT_EQ(b.solver, "sparse-ipm");
  ASSERT_EQ(a.status, SdpStatus::kOptimal) << a.solver_status;
  ASSERT_EQ(b.status, SdpStatus::kOptimal) << b.solver_status;
  EXPECT_GE(b.min_block_eigenvalue, 0.0);
  EXPECT_NEAR(b.objective, a.objective, 1e-5 * std::abs(a.objective));
  for (std::size_t k = 0; k < nodes.size(); ++k)
    EXPECT_TRUE(test::matricesNear(b.P[k], a.P[k], 1e-4 * a.P[k].norm(), 1e-3)) << "node " << nodes[k].id;
  const auto cert = checkCertificate(nodes, b.K, b.P);
  EXPECT_TRUE(cert.worst.holds) << cert.worst.worst_margin;
  EXPECT_EQ(cert.checked, 12);
  // Auto: this small SDP stays on the backend; with a threshold below its size it goes sparse.
  EXPECT_EQ(solveLmi(nodes, LmiOptions{}, *backend).solver, "csdp");
  LmiOptions oa;
  oa.sparse_min_variables = 10;
  const auto c = solveLmi(nodes, oa, *backend);
  EXPECT_EQ(c.solver, "sparse-ipm");
  EXPECT_TRUE(checkCertificate(nodes, c.K, c.P).worst.holds);
}

// The certificate, not the solver, decides: the sparse point fails the certificate of a graph with
// a condition the LMI did not contain (an extra vertex, an extra edge), and an infeasible LMI on
// the sparse path is not certified.
TEST(LmiSparse, SparsePathIsUncertifiedWhenAConditionIsViolated) {
  auto nodes = chainNodes();
  auto backend = makeCsdpBackend();
  LmiOptions os;
  os.path = LmiSolverPath::kSparse;
  const auto sol = solveLmi(nodes, os, *backend);
  ASSERT_TRUE(checkCertificate(nodes, sol.K, sol.P).worst.holds);
  auto more = nodes;
  more[1].vertices.push_back({1.3 * more[1].vertices[0].A, more[1].vertices[0].B});
  const auto bad = checkCertificate(more, sol.K, sol.P);
  EXPECT_FALSE(bad.worst.holds);
  EXPECT_LT(bad.worst.worst_margin, 0.0);
  EXPECT_EQ(bad.worst.node, 6);
  EXPECT_EQ(bad.worst.vertex, 2);
  // Tampered gain.
  auto K = sol.K;
  K[2](0, 1) += 5.0;
  EXPECT_FALSE(checkCertificate(nodes, K, sol.P).worst.holds);
  // x⁺ = 2x without input authority: no P decreases.
  MatrixXd A = 2.0 * MatrixXd::Identity(1, 1), B = MatrixXd::Zero(1, 1);
  const std::vector<LmiNode> hopeless = {singleNode(A, B, MatrixXd::Identity(1, 1), MatrixXd::Identity(1, 1))};
  const auto h = solveLmi(hopeless, os, *backend);
  EXPECT_EQ(h.solver, "sparse-ipm");
  EXPECT_NE(h.status, SdpStatus::kOptimal) << h.solver_status;
  if (h.solved_point) {
    EXPECT_FALSE(checkCertificate(hopeless, h.K, h.P).worst.holds);
  }
}

// The sparse method on a small known problem: min y s.t. [y 1; 1 y] ⪰ 0 → y = 1.
TEST(LmiSparse, SmallKnownProblem) {
  StructuredSdp p;
  StructuredSdp::Block b;
  b.basis = MatrixXd::Identity(2, 2);
  b.constant = (MatrixXd(2, 2) << 0, 1, 1, 0).finished();
  b.terms = {{0, 0, 0, 0.5}, {0, 1, 1, 0.5}};
  p.blocks.push_back(b);
  p.c = VectorXd::Ones(1);
  p.group_start = {0, 1};
  const auto s = solveStructuredSdp(p, SdpOptions{});
  ASSERT_EQ(s.status, SdpStatus::kOptimal) << s.solver_status;
  EXPECT_NEAR(s.y[0], 1.0, 1e-6);
  EXPECT_GT(s.iterations, 1);
  p.group_start = {0, 2};
  EXPECT_EQ(solveStructuredSdp(p, SdpOptions{}).status, SdpStatus::kInvalid);
}

}  // namespace
}  // namespace tubewalk::design
