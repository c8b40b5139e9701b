#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <unistd.h>

#include "matrix_compare.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/graph/problem.hpp"

namespace tubewalk::graph {
namespace {

constexpr double kPi = std::numbers::pi;

// Line numbers matter: the error tests below edit single lines of this text.
const char* const kBase =
    "name: t\n"                                                                        // 1
    "model:\n"                                                                         // 2
    "  name: crazyflie_longitudinal\n"                                                 // 3
    "  parameters: {coriolis: false}\n"                                                // 4
    "sample_time: 0.04\n"                                                              // 5
    "discretization: {method: euler, substeps: 1}\n"                                   // 6
    "partition:\n"                                                                     // 7
    "  coordinate: theta\n"                                                            // 8
    "  cells: 8\n"                                                                     // 9
    "  edges: {rate_bound: 3.0}\n"                                                     // 10
    "bounds:\n"                                                                        // 11
    "  state_error: {x: 0.3, z: 0.2, theta: 0.1, v_f: 0.1, v_u: 0.1, iz: 0.2}\n"      // 12
    "  input_limits: {T: [0.0, 0.6], omega: [-3.0, 3.0]}\n"                            // 13
    "weights:\n"                                                                       // 14
    "  L: [10, 10, 1, 1, 1, 1]\n"                                                      // 15
    "  R: [898.885, 1]\n";                                                             // 16

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> v;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& l : v) s += l + "\n";
  return s;
}

/// Base text with line `line` (1-based) replaced by `text` (empty: deleted; line 0: appended).
std::string edit(int line, const std::string& text, bool remove = false) {
  auto v = lines(kBase);
  if (line == 0) {
    v.push_back(text);
  } else if (remove) {
    v.erase(v.begin() + (line - 1));
  } else {
    v[static_cast<std::size_t>(line - 1)] = text;
  }
  return join(v);
}

std::string errorOf(const std::string& text) {
  try {
    (void)parseProblem(text, "p.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Problem, BaseTextLoads) {
  const Problem p = parseProblem(kBase, "p.yaml");
  EXPECT_EQ(p.graph.size(), 8);
  EXPECT_EQ(p.graph.edgeCount(), 24);
  EXPECT_EQ(p.hash.size(), 16u);
}

struct BadCase {
  std::string name;
  std::string text;
  std::string expected;
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

class BadProblem : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadProblem, GivesItsErrorLine) { EXPECT_EQ(errorOf(GetParam().text), GetParam().expected); }

const std::string kTop =
    "name, model, sample_time, discretization, partition, center, input_center, bounds, weights, design, sets, mpc";

INSTANTIATE_TEST_SUITE_P(
    Graph, BadProblem,
    ::testing::Values(
        BadCase{"MalformedYaml", edit(9, "  cells: [8"),
                "p.yaml:10: (document): malformed YAML: end of sequence flow not found"},
        BadCase{"EmptyDocument", "# nothing here\n",
                "p.yaml:1: (document): empty file: a problem file must be a YAML mapping (see docs/problem-format.md)"},
        BadCase{"TopLevelNotAMapping", "- a\n- b\n",
                "p.yaml:1: (document): (sequence): must be a YAML mapping of sections (name, model, sample_time, ...)"},
        BadCase{"UnknownTopLevelKey", edit(0, "colour: red"),
                "p.yaml:17: colour: red: unknown key; allowed keys of the top level: " + kTop},
        BadCase{"UnknownNestedKey", edit(9, "  cell: 8"),
                "p.yaml:9: partition.cell: 8: unknown key; allowed keys of partition: coordinate, cells, boundaries, "
                "range, offset, wrap, use, centers, edges"},
        BadCase{"DuplicateKey", edit(9, "  cells: 8\n  cells: 4"), "p.yaml:10: partition.cells: 4: duplicate key"},
        BadCase{"MissingRequiredKey", edit(5, "", true),
                "p.yaml:1: sample_time: (missing): required number is missing"},
        BadCase{"WrongTypeString", edit(5, "sample_time: fast"), "p.yaml:5: sample_time: fast: must be a number"},
        BadCase{"WrongTypeMapping", edit(9, "  cells: {n: 8}"),
                "p.yaml:9: partition.cells: (mapping): must be an integer"},
        BadCase{"WrongTypeNotInteger", edit(6, "discretization: {substeps: 1.5}"),
                "p.yaml:6: discretization.substeps: 1.5: must be an integer"},
        BadCase{"WrongTypeBoolParameter", edit(4, "  parameters: {coriolis: 2}"),
                "p.yaml:4: model.parameters.coriolis: 2: must be true or false"},
        BadCase{"UnknownTubeKind", edit(0, "sets: {tube: per_cell}"),
                "p.yaml:17: sets.tube: per_cell: must be common or per_node"},
        BadCase{"UnknownTerminalKind", edit(0, "sets: {terminal: minimal}"),
                "p.yaml:17: sets.terminal: minimal: must be maximal or scaled_tube"},
        BadCase{"OutOfRangeInteger", edit(9, "  cells: 0"),
                "p.yaml:9: partition.cells: 0: must be an integer in [1, 4096]"},
        BadCase{"OutOfRangeNumber", edit(5, "sample_time: -0.04"), "p.yaml:5: sample_time: -0.04: must be > 0"},
        BadCase{"OutOfRangeModelParameter", edit(4, "  parameters: {mass: -1}"),
                "p.yaml:4: model.parameters.mass: -1: must be > 0"},
        BadCase{"HugeNumber", edit(5, "sample_time: 1e999"),
                "p.yaml:5: sample_time: 1e999: out of range of a double (|value| > 1.8e308)"},
        BadCase{"HugeInteger", edit(9, "  cells: 99999999999999999999999"),
                "p.yaml:9: partition.cells: 99999999999999999999999: must be an integer in [1, 4096]"},
        BadCase{"NotANumber", edit(5, "sample_time: .nan"), "p.yaml:5: sample_time: .nan: must be a finite number"},
        BadCase{"Infinity", edit(5, "sample_time: .inf"), "p.yaml:5: sample_time: .inf: must be a finite number"},
        BadCase{"UnknownModel", edit(3, "  name: quadrotor"),
                "p.yaml:3: model.name: quadrotor: unknown model; known: crazyflie_longitudinal, pendulum"},
        BadCase{"UnknownModelParameter", edit(4, "  parameters: {mas: 0.03}"),
                "p.yaml:4: model.parameters.mas: 0.03: unknown parameter of crazyflie_longitudinal; known: mass, "
                "gravity, coriolis"},
        BadCase{"UnknownState", edit(12, "  state_error: {y: 0.3}"),
                "p.yaml:12: bounds.state_error.y: 0.3: unknown state; known: x, z, theta, v_f, v_u, iz"},
        BadCase{"MissingState", edit(12, "  state_error: {x: 0.3, z: 0.2, theta: 0.1, v_f: 0.1, v_u: 0.1}"),
                "p.yaml:12: bounds.state_error: iz is missing: must give every state (x, z, theta, v_f, v_u, iz)"},
        BadCase{"UnknownSchedulingState", edit(8, "  coordinate: phi"),
                "p.yaml:8: partition.coordinate: phi: unknown state; known: x, z, theta, v_f, v_u, iz"},
        BadCase{"BadChoice", edit(6, "discretization: {method: midpoint}"),
                "p.yaml:6: discretization.method: midpoint: must be one of euler, rk4"},
        BadCase{"EmptyInterval", edit(13, "  input_limits: {T: [0.6, 0.0], omega: [-3.0, 3.0]}"),
                "p.yaml:13: bounds.input_limits.T: [0.6, 0]: lower must be < upper"},
        BadCase{"DuplicateCellId", edit(9, "  cells: 8\n  use: [0, 1, 0]"),
                "p.yaml:10: partition.use[2]: 0: duplicate cell id"},
        BadCase{"CellIdOutOfRange", edit(9, "  cells: 8\n  use: [0, 8]"),
                "p.yaml:10: partition.use[1]: 8: must be an integer in [0, 7]"},
        BadCase{"EdgeToUnusedCell", edit(10, "  use: [0, 1]\n  edges: [[0, 1], [1, 2]]"),
                "p.yaml:11: partition.edges[1][1]: 2: cell 2 is not a node (see partition.use)"},
        BadCase{"DuplicateEdge", edit(10, "  edges: [[0, 1], [0, 1]]"),
                "p.yaml:10: partition.edges[1]: 0 -> 1: duplicate edge"},
        BadCase{"NegativeRateBound", edit(10, "  edges: {rate_bound: -1}"),
                "p.yaml:10: partition.edges.rate_bound: -1: must be >= 0"},
        BadCase{"WrapSpanNot2Pi", edit(9, "  boundaries: [0, 1, 2]"),
                "p.yaml:9: partition.boundaries: span 2: a wrapped partition must span exactly 2*pi (within 1e-6)"},
        BadCase{"BoundariesNotIncreasing", edit(9, "  wrap: false\n  boundaries: [0, 1, 1]"),
                "p.yaml:10: partition.boundaries[2]: 1: boundaries must be strictly increasing"},
        BadCase{"CellsAndBoundaries", edit(9, "  cells: 8\n  boundaries: [0, 6.283185307179586]"),
                "p.yaml:8: partition: (mapping): give exactly one of cells or boundaries"},
        BadCase{"CentreOutsideCell", edit(9, "  cells: 2\n  centers: [0, 0.5]"),
                "p.yaml:10: partition.centers[1]: 0.5: must lie in its cell [1.570796327, 4.71238898)"},
        BadCase{"NotPositiveDefiniteWeight", edit(15, "  L: [10, 10, 1, 1, 1, 0]"),
                "p.yaml:15: weights.L: min eigenvalue 0: must be symmetric positive definite"},
        BadCase{"NegativeDefiniteWeight", edit(16, "  R: [[1, 2], [2, 1]]"),
                "p.yaml:16: weights.R: min eigenvalue -1: must be symmetric positive definite"},
        BadCase{"NonSymmetricWeight", edit(16, "  R: [[1, 0.5], [0, 1]]"),
                "p.yaml:16: weights.R: (matrix): must be symmetric"},
        BadCase{"WeightWrongSize", edit(15, "  L: [10, 10]"),
                "p.yaml:15: weights.L: 2 entries: must have 6 diagonal entries or 6 rows of 6"},
        BadCase{"WeightForUnknownNode", edit(0, "  nodes: {9: {R: [1, 1]}}"),
                "p.yaml:17: weights.nodes.9: 9: must be an integer in [0, 7]"},
        BadCase{"WeightForUnusedNode", edit(9, "  cells: 8\n  use: [0]") + "  nodes: {3: {R: [1, 1]}}\n",
                "p.yaml:18: weights.nodes.3: 3: is not a node of the graph (see partition.use)"},
        BadCase{"JacobianRangeOnSchedulingState",
                edit(13, "  input_limits: {T: [0.0, 0.6], omega: [-3.0, 3.0]}\n  jacobian_ranges: {theta: [-1, 1]}"),
                "p.yaml:14: bounds.jacobian_ranges.theta: (range): is the scheduling coordinate; its range is the "
                "cell plus state_error"},
        BadCase{"InputCentreOutsideLimits", edit(13, "  input_limits: {T: [0.0, 0.3], omega: [-3.0, 3.0]}"),
                "p.yaml:13: bounds.input_limits: (limits): the input centre of node 0 lies outside input_limits"},
        BadCase{"MpcHorizonOutOfRange", edit(0, "mpc: {horizon: 0}"),
                "p.yaml:17: mpc.horizon: 0: must be an integer in [1, 1000]"},
        BadCase{"DesignGammaOutOfRange", edit(0, "design: {gamma: 1.5}"),
                "p.yaml:17: design.gamma: 1.5: must be in (0, 1]"}),
    [](const ::testing::TestParamInfo<BadCase>& i) { return i.param.name; });

std::string loadError(const std::string& path) {
  try {
    (void)loadProblem(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Problem, MissingFileDirectoryAndEmptyFile) {
  const auto dir = std::filesystem::temp_directory_path() / ("tubewalk_graph_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string missing = (dir / "nope.yaml").string();
  EXPECT_EQ(loadError(missing), missing + ": cannot read problem file: no such file");
  EXPECT_EQ(loadError(dir.string()), dir.string() + ": cannot read problem file: is a directory");
  const std::string empty = (dir / "empty.yaml").string();
  { std::ofstream(empty).flush(); }
  EXPECT_EQ(loadError(empty),
            empty + ":1: (document): empty file: a problem file must be a YAML mapping (see docs/problem-format.md)");
  std::filesystem::remove_all(dir);
}

// Nothing crashes: every truncation and every single-line deletion of the example file either
// loads or gives an InputError.
TEST(Problem, TruncatedAndMutilatedFilesGiveInputErrors) {
  std::ifstream in(std::string(TUBEWALK_SOURCE_DIR) + "/examples/problems/crazyflie_forward.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  ASSERT_GT(text.size(), 100u);
  int errors = 0;
  for (std::size_t n = 0; n < text.size(); n += 3) {
    try {
      (void)parseProblem(text.substr(0, n), "cut.yaml");
    } catch (const InputError& e) {
      ++errors;
      EXPECT_EQ(std::string(e.what()).rfind("cut.yaml:", 0), 0u) << e.what();
    }
  }
  EXPECT_GT(errors, 0);
  const auto v = lines(text);
  for (std::size_t k = 0; k < v.size(); ++k) {
    auto w = v;
    w.erase(w.begin() + static_cast<long>(k));
    try {
      (void)parseProblem(join(w), "del.yaml");
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("del.yaml:", 0), 0u) << e.what();
    }
  }
}

TEST(Problem, NumbersAreDecimalUnquotedAndBounded) {
  // Issue 16: hex and quoted numbers were accepted; subnormals were accepted here but refused in
  // REF.csv (now accepted in both); values beyond 1e12 let sums and products overflow.
  EXPECT_EQ(errorOf(edit(5, "sample_time: 0x1p-5")), "p.yaml:5: sample_time: 0x1p-5: must be a decimal number (no hex)");
  EXPECT_EQ(errorOf(edit(5, "sample_time: \"0.04\"")), "p.yaml:5: sample_time: 0.04: must be a number, not a quoted string");
  EXPECT_EQ(errorOf(edit(9, "  cells: '8'")), "p.yaml:9: partition.cells: 8: must be an integer, not a quoted string");
  EXPECT_EQ(errorOf(edit(9, "  cells: 0x8")), "p.yaml:9: partition.cells: 0x8: must be an integer");
  EXPECT_EQ(errorOf(edit(5, "sample_time: 1e-320")), "(no error)");
  EXPECT_EQ(errorOf(edit(12, "  state_error: {x: 1e13, z: 0.2, theta: 0.1, v_f: 0.1, v_u: 0.1, iz: 0.2}")),
            "p.yaml:12: bounds.state_error.x: 1e13: must be within +-1e12 (values are physical quantities in SI units)");
}

TEST(Problem, PartitionValuesStayFinite) {
  // Issue 16: boundaries and offsets near 1e308 made the cell centres overflow to inf.
  const std::string b = "  coordinate: theta\n  wrap: false\n  boundaries: [-1e300, 1e300]\n  edges: {rate_bound: 3}";
  std::string text = edit(8, b);
  text = text.replace(text.find("  cells: 8\n"), 11, "");
  text = text.replace(text.find("  edges: {rate_bound: 3.0}\n"), 27, "");
  EXPECT_EQ(errorOf(text), "p.yaml:10: partition.boundaries[0]: -1e300: must be within +-1e12 (values are physical "
                           "quantities in SI units)");
}

TEST(Problem, DevicesFifosAndDeepNestingAreRefused) {
  // Issue 16: `tubewalk graph /dev/zero` read forever (900 MB after 60 s).
  EXPECT_EQ(loadError("/dev/zero"), "/dev/zero: cannot read problem file: not a regular file (device, FIFO or socket)");
  EXPECT_NE(errorOf("a: " + std::string(100000, '[')).find("nest at most 64 levels"), std::string::npos);
}

Problem example(const std::string& name) {
  return loadProblem(std::string(TUBEWALK_SOURCE_DIR) + "/examples/problems/" + name);
}

TEST(Problem, PaperRingExample) {
  const Problem p = example("crazyflie_8cells.yaml");
  EXPECT_EQ(p.name, "crazyflie_8cells");
  EXPECT_EQ(p.model->name(), "crazyflie_longitudinal");
  EXPECT_DOUBLE_EQ(p.discretization.sample_time, 0.04);
  EXPECT_EQ(p.discretization.method, core::DiscretizationMethod::kEuler);
  EXPECT_EQ(p.discretization.substeps, 1);
  EXPECT_EQ(p.mpc.horizon, 6);
  const PartitionGraph& g = p.graph;
  ASSERT_EQ(g.size(), 8);
  EXPECT_EQ(g.edgeCount(), 24);
  EXPECT_EQ(g.schedulingStates(), std::vector<int>{2});
  const double mg = 0.034 * 9.81;
  for (const Node& n : g.nodes()) {
    const double th = std::remainder(n.id * kPi / 4, 2 * kPi);  // representative in (−π, π]
    EXPECT_NEAR(n.theta[0], n.id == 4 ? kPi : th, 1e-12) << n.id;
    EXPECT_NEAR(n.cell.lower[0], n.theta[0] - kPi / 8, 1e-12);
    EXPECT_NEAR(n.cell.upper[0], n.theta[0] + kPi / 8, 1e-12);
    EXPECT_EQ(g.successors(n.id), ([&] {
                std::vector<int> s{(n.id + 7) % 8, n.id, (n.id + 1) % 8};
                std::sort(s.begin(), s.end());
                return s;
              }()));
    // region = cell ⊕ state_error on θ, jacobian_ranges on v_f, v_u, centre ± error elsewhere
    EXPECT_NEAR(n.region.lower[2], n.cell.lower[0] - 0.1, 1e-12);
    EXPECT_NEAR(n.region.upper[2], n.cell.upper[0] + 0.1, 1e-12);
    EXPECT_DOUBLE_EQ(n.region.lower[3], -0.1);
    EXPECT_DOUBLE_EQ(n.region.upper[4], 0.1);
    EXPECT_DOUBLE_EQ(n.region.lower[0], -0.3);
    EXPECT_DOUBLE_EQ(n.region.upper[1], 0.2);
    EXPECT_DOUBLE_EQ(n.region.upper[5], 0.2);
    EXPECT_DOUBLE_EQ(n.x_center[2], n.theta[0]);
    EXPECT_DOUBLE_EQ(n.x_center[0], 0.0);
    EXPECT_NEAR(n.u_center[0], mg, 1e-15);
    EXPECT_DOUBLE_EQ(n.u_center[1], 0.0);
    EXPECT_DOUBLE_EQ(n.input_region.lower[0], 0.0);
    EXPECT_DOUBLE_EQ(n.input_region.upper[0], 0.6);
    EXPECT_DOUBLE_EQ(n.input_region.upper[1], 3.0);
    EXPECT_DOUBLE_EQ(n.L(0, 0), 10.0);
    EXPECT_DOUBLE_EQ(n.L(5, 5), 1.0);
    EXPECT_DOUBLE_EQ(n.L(0, 1), 0.0);
    EXPECT_NEAR(n.R(0, 0) * mg * mg, 100.0, 1e-9);
  }
  EXPECT_DOUBLE_EQ(p.bounds.disturbance.upper[3], 1e-3);
  EXPECT_DOUBLE_EQ(p.bounds.state_error[4], 0.1);
  EXPECT_DOUBLE_EQ(p.bounds.input_error[0], 0.3);  // default: half the input range
  EXPECT_TRUE(std::isinf(p.bounds.jacobian_ranges.upper[0]));
}

TEST(Problem, ForwardExample) {
  const Problem p = example("crazyflie_forward.yaml");
  const PartitionGraph& g = p.graph;
  EXPECT_EQ(g.ids(), (std::vector<int>{0, 1, 7}));
  EXPECT_EQ(g.edgeCount(), 7);
  EXPECT_NEAR(g.node(7).theta[0], -kPi / 4, 1e-12);
  EXPECT_NEAR(g.node(7).cell.lower[0], -3 * kPi / 8, 1e-12);
  EXPECT_EQ(g.nodeOf(VectorXd::Zero(6)), std::optional<int>(0));
  VectorXd x = VectorXd::Zero(6);
  x[2] = -0.5;
  EXPECT_EQ(g.nodeOf(x), std::optional<int>(7));
  x[2] = 2 * kPi - 0.5;
  EXPECT_EQ(g.nodeOf(x), std::optional<int>(7));
}

TEST(Problem, OptionsExplicitEdgesAndNodeWeights) {
  const std::string text = edit(10,
                                "  use: [0, 1, 2]\n  edges: [[0, 1], [1, 2], [2, 2]]\n  offset: 0.1\n"
                                "  centers: [0, 0.8, 1.5, 2.4, 3.2, 4.0, 4.7, 5.5]") +
                           "  nodes: {1: {L: [[2, 1, 0, 0, 0, 0], [1, 2, 0, 0, 0, 0], [0, 0, 1, 0, 0, 0], "
                           "[0, 0, 0, 1, 0, 0], [0, 0, 0, 0, 1, 0], [0, 0, 0, 0, 0, 1]]}}\n"
                           "center: {z: 0.5}\n"
                           "input_center: {T: 0.3, omega: 0.0}\n"
                           "design: {common_q: true, objective: min_eigenvalue, enclosure: interval, "
                           "state_scale: {x: 1, z: 1, theta: 1, v_f: 1, v_u: 1, iz: 1}}\n"
                           "sets: {compute: false, tube: per_node, terminal: scaled_tube, extra_directions: [[1, 0, 0, 0, 0, 0]]}\n"
                           "mpc: {horizon: 10, terminal: soft, tube_start: fixed}\n";
  const Problem p = parseProblem(text, "p.yaml");
  const PartitionGraph& g = p.graph;
  EXPECT_EQ(g.edges(), (std::vector<std::pair<int, int>>{{0, 1}, {1, 2}, {2, 2}}));
  EXPECT_FALSE(g.hasEdge(0, 0));
  EXPECT_NEAR(g.node(1).theta[0], 0.9, 1e-12);  // offset shifts the centres too
  EXPECT_NEAR(g.node(1).cell.lower[0], 0.1 + kPi / 8, 1e-12);
  EXPECT_DOUBLE_EQ(g.node(1).L(0, 1), 1.0);
  EXPECT_DOUBLE_EQ(g.node(0).L(0, 1), 0.0);
  EXPECT_DOUBLE_EQ(g.node(2).x_center[1], 0.5);
  EXPECT_DOUBLE_EQ(g.node(2).region.lower[1], 0.3);
  EXPECT_DOUBLE_EQ(g.node(2).u_center[0], 0.3);
  EXPECT_TRUE(p.design.common_q);
  EXPECT_EQ(p.design.objective, DesignObjective::kMinEigenvalue);
  EXPECT_EQ(p.design.enclosure, EnclosureMethod::kInterval);
  EXPECT_EQ(p.design.state_scale.size(), 6);
  EXPECT_FALSE(p.sets.compute);
  EXPECT_EQ(p.sets.tube, "per_node");
  EXPECT_EQ(p.sets.terminal, "scaled_tube");
  ASSERT_EQ(p.sets.extra_directions.size(), 1u);
  EXPECT_EQ(p.mpc.horizon, 10);
  EXPECT_EQ(p.mpc.terminal, core::TerminalMode::kSoft);
  EXPECT_EQ(p.mpc.tube_start, core::TubeStart::kFixed);
}

TEST(Problem, IntervalPartitionOfAPendulum) {
  const std::string text =
      "model: {name: pendulum, parameters: {damping: 0.2}}\n"
      "sample_time: 0.01\n"
      "discretization: {method: rk4, substeps: 2}\n"
      "partition: {coordinate: phi_dot, cells: 4, range: [-2, 2], edges: {rate_bound: 60}}\n"
      "bounds:\n"
      "  state_error: {phi: 0.1, phi_dot: 0.2}\n"
      "  input_limits: {tau: [-5, 5]}\n"
      "  disturbance: {phi: [-0.001, 0.002]}\n"
      "weights: {L: [1, 1], R: [0.1]}\n";
  const Problem p = parseProblem(text, "pend.yaml");
  EXPECT_EQ(p.name, "pend");
  EXPECT_EQ(p.discretization.method, core::DiscretizationMethod::kRk4);
  const PartitionGraph& g = p.graph;
  ASSERT_EQ(g.size(), 4);
  EXPECT_FALSE(g.coordinates()[0].wrap);  // phi_dot is not an angle
  // δ = 0.6 < cell width 1: neighbours only, no wrap from cell 3 to cell 0.
  EXPECT_EQ(g.edgeCount(), 10);
  EXPECT_FALSE(g.hasEdge(3, 0));
  EXPECT_DOUBLE_EQ(g.node(0).cell.lower[0], -2.0);
  EXPECT_DOUBLE_EQ(g.node(0).region.lower[1], -2.2);
  EXPECT_DOUBLE_EQ(p.bounds.disturbance.upper[0], 0.002);
  EXPECT_DOUBLE_EQ(p.bounds.disturbance.lower[1], 0.0);
}

}  // namespace
}  // namespace tubewalk::graph
