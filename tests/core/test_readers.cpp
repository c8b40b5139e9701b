// Hardening of the readers (issue 16): every case the mutation fuzzer found, one test each.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "tubewalk/core/design_artifact.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/core/input_file.hpp"
#include "tubewalk/core/reference.hpp"

namespace tubewalk::core {
namespace {

DesignArtifact sample() {
  DesignArtifact d;
  d.model = "pendulum";
  d.state_names = {"phi", "phi_dot"};
  d.input_names = {"tau"};
  d.angle_states = {true, false};
  d.scheduling_states = {0};
  d.scheduling_wrap = {true};
  d.feasible = true;
  NodeDesign n;
  n.id = 4;
  n.theta = VectorXd::Constant(1, 0.5);
  n.cell = Box(VectorXd::Constant(1, 0.2), VectorXd::Constant(1, 0.8));
  n.successors = {4};
  n.region = Box::symmetric(VectorXd::Ones(2));
  n.input_region = Box::symmetric(VectorXd::Ones(1));
  n.x_center = VectorXd::Zero(2);
  n.u_center = VectorXd::Zero(1);
  n.K = (MatrixXd(1, 2) << 1.5, 0.25).finished();
  n.P = (MatrixXd(2, 2) << 2, 0.1, 0.1, 3).finished();
  n.A = MatrixXd::Identity(2, 2);
  n.B = MatrixXd::Ones(2, 1);
  n.L = MatrixXd::Identity(2, 2);
  n.R = MatrixXd::Identity(1, 1);
  n.terminal_set = HPolytope::fromBox(Box::symmetric(VectorXd::Ones(2)));
  d.nodes.push_back(n);
  d.sets.computed = true;
  d.sets.rpi = HPolytope::fromBox(Box::symmetric(VectorXd::Constant(2, 0.1)));
  d.sets.tightened_state = HPolytope::fromBox(Box::symmetric(VectorXd::Constant(2, 0.5)));
  d.sets.input_limits = Box::symmetric(VectorXd::Ones(1));
  return d;
}

/// 1-based line of the first occurrence of `needle` in `text`.
int lineOf(const std::string& text, const std::string& needle, std::size_t from = 0) {
  const auto pos = text.find(needle, from);
  EXPECT_NE(pos, std::string::npos) << needle;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(pos), '\n'));
}

/// Replaces the first `what` at or after `after` (a key) with `with`.
std::string edit(std::string text, const std::string& after, const std::string& what, const std::string& with) {
  const auto a = text.find(after);
  EXPECT_NE(a, std::string::npos) << after;
  const auto p = text.find(what, a);
  EXPECT_NE(p, std::string::npos) << what;
  return text.replace(p, what.size(), with);
}

/// designFromJson must throw InputError in the full form `d.json:LINE: field: value: rule`.
InputError designError(const std::string& text) {
  try {
    (void)designFromJson(text, "d.json");
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "d.json");
    EXPECT_GT(e.line(), 0) << e.what();
    EXPECT_FALSE(e.field().empty()) << e.what();
    EXPECT_LE(std::string(e.what()).size(), 2048u);
    return e;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not an InputError: " << e.what();
    return InputError("", "", "");
  }
  ADD_FAILURE() << "accepted";
  return InputError("", "", "");
}

const std::string kGood = toJson(sample());

TEST(Readers, TheSampleDesignIsAccepted) { EXPECT_NO_THROW((void)designFromJson(kGood, "d.json")); }

TEST(Readers, RegionBoundsOfDifferentSizesAreAnInputErrorWithTheLine) {
  // Was: abort "Box bounds of different sizes" (core/src/sets.cpp) in every reader.
  const std::string bad = edit(kGood, "\"region\"", "\"upper\": [", "\"upper\": [1.0, ");
  const InputError e = designError(bad);
  EXPECT_EQ(e.field(), "nodes[0].region.upper");
  EXPECT_EQ(e.line(), lineOf(bad, "\"upper\"", bad.find("\"region\"")));
}

TEST(Readers, PolytopeColumnCountsAreChecked) {
  // Was: 1-column terminal_set.H aborted in GlpkLpSolver::maximize; a wrong column count of
  // sets.tightened_state.H corrupted the heap in `sets --plot`.
  std::string bad = edit(kGood, "\"terminal_set\"", "1.0,", "");
  InputError e = designError(bad);
  EXPECT_NE(e.field().find("terminal_set.H"), std::string::npos) << e.what();
  bad = edit(kGood, "\"tightened_state\"", "[\n", "[\n [0.0, 0.0, 0.0],\n");
  e = designError(bad);
  EXPECT_NE(e.field().find("sets.tightened_state.H"), std::string::npos) << e.what();
  EXPECT_NE(e.rule().find("one per state"), std::string::npos) << e.what();
}

TEST(Readers, HugeCoefficientsAreRefused) {
  // Was: one ±1e308 coefficient in sets.rpi.H made GLPK abort (spxchuzr.c).
  const std::string bad = edit(kGood, "\"rpi\"", "1.0", "-1e308");
  const InputError e = designError(bad);
  EXPECT_NE(e.field().find("sets.rpi.H"), std::string::npos) << e.what();
  EXPECT_NE(e.rule().find("1e+12"), std::string::npos) << e.what();
}

TEST(Readers, DeepNestingIsRefusedWithoutRecursion) {
  // Was: 100 000 nested lists overflowed the stack (the error path dumped the value).
  const std::string deep = "{\"format_version\": " + std::string(100000, '[') + std::string(100000, ']') + "}";
  const InputError e = designError(deep);
  EXPECT_NE(e.rule().find("nests at most 64"), std::string::npos) << e.what();
  const std::string open_only = std::string(100000, '[');
  EXPECT_THROW((void)designFromJson(open_only, "d.json"), InputError);
}

TEST(Readers, NumbersBeyondDoubleRangeAreExit2) {
  // Was: nlohmann out_of_range (exit 1).
  const std::string bad = edit(kGood, "\"sample_time\"", "0.04", "1e999");
  const InputError e = designError(bad);
  EXPECT_EQ(e.line(), lineOf(bad, "1e999"));
  EXPECT_NE(e.rule().find("1.8e308"), std::string::npos) << e.what();
}

TEST(Readers, ANodeWithoutThetaIsAnInputError) {
  // Was: json type_error (exit 1).
  const std::string bad = edit(kGood, "\"theta\"", "\"theta\"", "\"theta_x\"");
  const InputError e = designError(bad);
  EXPECT_EQ(e.field(), "nodes[0].theta");
  EXPECT_EQ(e.rule(), "missing key");
}

TEST(Readers, AHugeHorizonIsRefused) {
  // Was: std::bad_alloc (exit 1) for mpc.horizon 2000000000.
  const std::string bad = edit(kGood, "\"horizon\"", "6", "2000000000");
  const InputError e = designError(bad);
  EXPECT_EQ(e.field(), "mpc.horizon");
  EXPECT_EQ(e.rule(), "must be an integer in [1, 1000]");
}

TEST(Readers, TypesAreStrict) {
  // Was: "id": true read as node 1; theta [null] made the centre overflow to inf.
  InputError e = designError(edit(kGood, "\"id\"", "4", "true"));
  EXPECT_EQ(e.field(), "nodes[0].id");
  EXPECT_EQ(e.rule(), "must be an integer");
  e = designError(edit(kGood, "\"theta\"", "0.5", "[null]"));
  EXPECT_EQ(e.field(), "nodes[0].theta[0]");
  e = designError(edit(kGood, "\"id\"", "4", "2147483648"));
  EXPECT_EQ(e.rule(), "must be an integer in [0, 1000000000]");
  e = designError(edit(kGood, "\"feasible\"", "true", "1"));
  EXPECT_EQ(e.field(), "feasible");
}

TEST(Readers, SyntaxErrorsHaveTheLineAndAField) {
  std::string bad = kGood;
  bad.insert(bad.find("\"nodes\""), "\"x\": ,\n");
  const InputError e = designError(bad);
  EXPECT_EQ(e.line(), lineOf(bad, "\"x\": ,"));
  EXPECT_EQ(e.field(), "x");
}

TEST(Readers, MessagesAreBoundedAndEscaped) {
  // Was: whole values pasted (2.3 MB one-line message), U+202E echoed raw.
  const std::string big = edit(kGood, "\"model\"", "\"pendulum\"", "\"\u202e" + std::string(3000000, 'a') + "\"");
  const std::string with_ctl = edit(kGood, "\"discretization\"", "\"euler\"", "\"eu\u202eler\\u0007\"");
  const InputError e = designError(with_ctl);
  const std::string m = e.what();
  EXPECT_EQ(m.find("\u202e"), std::string::npos) << m;
  EXPECT_NE(m.find("\\u{202E}"), std::string::npos) << m;
  EXPECT_NE(m.find("\\x07"), std::string::npos) << m;
  const InputError e2 = designError(edit(big, "\"sample_time\"", "0.04", "-1"));  // an error after the big value
  EXPECT_LT(std::string(e2.what()).size(), 400u);
  const InputError long_value("f", std::string(100000, 'v') + "\n\x1b", "rule");
  EXPECT_LT(std::string(long_value.what()).size(), 200u);
  EXPECT_EQ(std::string(long_value.what()).find('\n'), std::string::npos);
}

TEST(Readers, WithinDoesNotDoubleThePrefix) {
  // Was: partition.partition[0].boundaries.
  const InputError e("partition[0].boundaries", "v", "rule");
  EXPECT_EQ(e.within("partition").field(), "partition[0].boundaries");
  EXPECT_EQ(InputError("cells", "v", "r").within("partition").field(), "partition.cells");
}

TEST(Readers, ReferenceNodeIdsAndNumbers) {
  const std::string head = "t,x_ref_phi,x_ref_phi_dot,u_ref_tau,node\n0,0,0,0,4\n";
  auto refError = [&](const std::string& row) {
    try {
      (void)referenceFromCsv(head + row, "r.csv");
    } catch (const InputError& e) {
      EXPECT_EQ(e.line(), 3) << e.what();
      return e;
    }
    ADD_FAILURE() << "accepted: " << row;
    return InputError("", "", "");
  };
  // Was: node 2147483648 wrapped to −2147483648 without a line.
  EXPECT_EQ(refError("0.04,0,0,0,2147483648\n").field(), "node");
  EXPECT_EQ(refError("0.04,0,0,0,-1\n").field(), "node");
  EXPECT_EQ(refError("0.04,0,0,0,1.5\n").field(), "node");
  // Hex and non-finite numbers are not numbers; beyond ±1e12 is refused.
  EXPECT_EQ(refError("0.04,0x10,0,0,4\n").rule(), "must be a decimal number (no hex)");
  EXPECT_EQ(refError("0.04,inf,0,0,4\n").rule(), "must be a finite number");
  EXPECT_EQ(refError("0.04,1e300,0,0,4\n").field(), "x_ref_phi");
  EXPECT_EQ(refError("0,0,0,0,4\n").field(), "t");  // times must increase, with the line
  // A subnormal is a number (as in YAML): accepted.
  const Reference r = referenceFromCsv(head + "0.04,1e-320,0,0,4\n", "r.csv");
  EXPECT_EQ(r.size(), 2);
}

TEST(Readers, DecimalSyntax) {
  double v = 0;
  EXPECT_FALSE(parseDecimal("1e-320", v).has_value());
  EXPECT_GT(v, 0.0);
  EXPECT_FALSE(parseDecimal("-2.5E+3", v).has_value());
  EXPECT_EQ(v, -2500.0);
  for (const char* bad : {"", "0x10", "1e", "1.2.3", " 1", "1 ", "nan", "inf", "1e999", "+", "--1", "1,5"})
    EXPECT_TRUE(parseDecimal(bad, v).has_value()) << bad;
}

TEST(Readers, OnlyRegularFilesOfBoundedSize) {
  // Was: `tubewalk graph /dev/zero` read forever; a FIFO blocked.
  EXPECT_THROW((void)readInputFile("/dev/zero", "problem file"), InputError);
  const std::string fifo = (std::filesystem::temp_directory_path() / ("tw_fifo_" + std::to_string(::getpid()))).string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  try {
    (void)readInputFile(fifo, "problem file");
    ADD_FAILURE() << "a FIFO was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
  }
  std::filesystem::remove(fifo);
  EXPECT_THROW((void)readInputFile(std::filesystem::temp_directory_path().string(), "problem file"), InputError);
  const std::string big = (std::filesystem::temp_directory_path() / ("tw_big_" + std::to_string(::getpid()))).string();
  std::ofstream(big) << std::string(2000, 'x');
  EXPECT_THROW((void)readInputFile(big, "problem file", 1000), InputError);
  EXPECT_EQ(readInputFile(big, "problem file", 2000).size(), 2000u);
  std::filesystem::remove(big);
  EXPECT_THROW((void)readDesignArtifact("/dev/zero"), InputError);
  EXPECT_THROW((void)readReference("/dev/zero"), InputError);
}

TEST(Readers, YamlTextGuards) {
  EXPECT_NO_THROW(checkYamlText("a: [1, [2, {b: 3}]]\n# [[[[ comment\nc: '[[[['\n", "y"));
  EXPECT_THROW(checkYamlText("a: " + std::string(100, '[') + "\n", "y"), InputError);
  EXPECT_THROW(checkYamlText(std::string(1000, '-').replace(1, 998, std::string(998, ' ')) + "x\n", "y"), InputError);
  std::string seq;
  for (int i = 0; i < 300; ++i) seq += "- ";
  EXPECT_THROW(checkYamlText(seq + "x\n", "y"), InputError);
  try {
    checkYamlText("a: 1\nb: \xff\n", "y.yaml");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 2);
    EXPECT_EQ(e.field(), "text");
  }
}

}  // namespace
}  // namespace tubewalk::core
