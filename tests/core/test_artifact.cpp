#include <gtest/gtest.h>

#include "matrix_compare.hpp"
#include "tubewalk/core/design_artifact.hpp"
#include "tubewalk/core/error.hpp"

namespace tubewalk::core {
namespace {

DesignArtifact sample() {
  DesignArtifact d;
  d.problem_hash = "0123456789abcdef";
  d.model = "pendulum";
  d.model_parameters = {{"mass", 1.0}};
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
  return d;
}

TEST(DesignArtifact, RoundTripsThroughJson) {
  const DesignArtifact d = sample();
  const DesignArtifact e = designFromJson(toJson(d));
  ASSERT_EQ(e.nodes.size(), 1u);
  EXPECT_EQ(e.nodes[0].id, 4);
  EXPECT_TRUE(test::matricesNear(e.nodes[0].K, d.nodes[0].K, 0.0));
  EXPECT_TRUE(test::matricesNear(e.nodes[0].P, d.nodes[0].P, 0.0));
  EXPECT_TRUE(test::matricesNear(e.nodes[0].terminal_set.H, d.nodes[0].terminal_set.H, 0.0));
  EXPECT_TRUE(test::matricesNear(e.sets.rpi.h, d.sets.rpi.h, 0.0));
  EXPECT_EQ(e.angle_states, d.angle_states);
  EXPECT_EQ(e.problem_hash, d.problem_hash);
}

TEST(DesignArtifact, RoundTripsThePlantCorrectionExactly) {
  DesignArtifact d = sample();
  // (1 + p + m) n rows: p = 2 parameters here, m = 1, n = 2.
  d.nodes[0].jacobian_correction = MatrixXd::Zero(8, 3);
  d.nodes[0].jacobian_correction(5, 1) = 0.1 / 3.0;
  d.nodes[0].jacobian_correction(7, 2) = -2.5e-7;
  const DesignArtifact e = designFromJson(toJson(d));
  EXPECT_TRUE(test::matricesNear(e.nodes[0].jacobian_correction, d.nodes[0].jacobian_correction, 0.0));
  // Without one, none is read back.
  EXPECT_EQ(designFromJson(toJson(sample())).nodes[0].jacobian_correction.size(), 0);
  // A C with the wrong number of rows for its terms is refused with the key.
  std::string j = toJson(d);
  const auto at = j.find("\"terms\"");
  ASSERT_NE(at, std::string::npos);
  const auto p0 = j.find_first_of("0123456789", at);
  j.replace(p0, j.find_first_not_of("0123456789", p0) - p0, "5");
  try {
    (void)designFromJson(j);
    ADD_FAILURE() << "no error";
  } catch (const InputError& err) {
    EXPECT_NE(std::string(err.what()).find("jacobian_correction.C"), std::string::npos) << err.what();
  }
}

TEST(DesignArtifact, PerNodeTubesRoundTripAndMalformedOnesAreRefused) {
  DesignArtifact d = sample();
  // A common artifact writes no tube key and reads back as common.
  EXPECT_EQ(toJson(d).find("\"tube\""), std::string::npos);
  EXPECT_EQ(designFromJson(toJson(d)).sets.tube, "common");
  d.sets.tube = "per_node";
  d.nodes[0].tube_offsets = (VectorXd(4) << 0.05, 0.1, 0.07, 0.1).finished();
  d.nodes[0].tightened_state = HPolytope::fromBox(Box::symmetric(VectorXd::Constant(2, 0.9)));
  const std::string txt = toJson(d);
  const DesignArtifact e = designFromJson(txt);
  EXPECT_EQ(e.sets.tube, "per_node");
  EXPECT_TRUE(test::matricesNear(e.nodes[0].tube_offsets, d.nodes[0].tube_offsets, 0.0));
  EXPECT_TRUE(test::matricesNear(e.nodes[0].tightened_state.h, d.nodes[0].tightened_state.h, 0.0));
  auto errorOf = [](const std::string& t) -> std::string {
    try {
      (void)designFromJson(t, "d.json");
    } catch (const InputError& err) {
      return err.what();
    }
    return "(no error)";
  };
  auto replaceFirst = [](std::string t, const std::string& from, const std::string& to) {
    const auto at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) t.replace(at, from.size(), to);
    return t;
  };
  // One offset too few.
  const std::string few = replaceFirst(txt, "0.05,", "");
  EXPECT_NE(errorOf(few).find("nodes[0].tube_offsets: 3 entries: must have 4 entries (one per row of sets.rpi.H)"),
            std::string::npos)
      << errorOf(few);
  // A negative offset: the tube would not contain 0.
  const std::string neg = replaceFirst(txt, "0.05,", "-0.05,");
  EXPECT_NE(errorOf(neg).find("nodes[0].tube_offsets[0]"), std::string::npos) << errorOf(neg);
  // A per-node artifact without a node's tightened box.
  DesignArtifact no_box = d;
  no_box.nodes[0].tightened_state = HPolytope();
  EXPECT_NE(errorOf(toJson(no_box)).find("tightened_state: (missing)"), std::string::npos) << errorOf(toJson(no_box));
  // A per-node design whose sets stopped before the tube (no sets.rpi): no node data, read fine.
  DesignArtifact early = sample();
  early.sets.tube = "per_node";
  early.sets.rpi = HPolytope();
  EXPECT_EQ(designFromJson(toJson(early)).sets.tube, "per_node");
  // An unknown kind, and per-node data in a common artifact.
  EXPECT_NE(errorOf(replaceFirst(txt, "\"per_node\"", "\"per_cell\"")).find("sets.tube: per_cell: must be common or per_node"),
            std::string::npos);
  DesignArtifact mixed = d;
  mixed.sets.tube = "common";
  EXPECT_NE(errorOf(toJson(mixed)).find("only with sets.tube: per_node"), std::string::npos) << errorOf(toJson(mixed));
}

TEST(DesignArtifact, BadFilesNameTheKey) {
  EXPECT_THROW((void)designFromJson("{ not json"), InputError);
  std::string txt = toJson(sample());
  const auto pos = txt.find("\"successors\"");
  ASSERT_NE(pos, std::string::npos);
  std::string bad = txt;
  bad.replace(txt.find('4', pos), 1, "9");  // successor 9 does not exist
  try {
    (void)designFromJson(bad, "d.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("d.json"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("not a node"), std::string::npos);
  }
  std::string wrong_version = txt;
  wrong_version.replace(txt.find("\"format_version\": 1"), 19, "\"format_version\": 7");
  EXPECT_THROW((void)designFromJson(wrong_version), InputError);
}

}  // namespace
}  // namespace tubewalk::core
