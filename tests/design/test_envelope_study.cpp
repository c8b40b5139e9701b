// Envelope study (issue 13, item 4): reader errors in FILE:LINE: field: value: rule form, a tiny
// disturbance envelope whose bisection result is checked against independent direct designs at
// the bracket ends, and the output files.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "tubewalk/core/error.hpp"
#include "tubewalk/design/design.hpp"
#include "tubewalk/design/envelope_study.hpp"
#include "tubewalk/design/sdp.hpp"
#include "tubewalk/graph/problem.hpp"

namespace tubewalk::design {
namespace {

namespace fs = std::filesystem;

fs::path testDir() {
  const fs::path dir = fs::path(TUBEWALK_BINARY_DIR) / "test_envelope_study";
  fs::create_directories(dir);
  return dir;
}

std::string writeFile(const std::string& name, const std::string& text) {
  const fs::path p = testDir() / name;
  std::ofstream(p) << text;
  return p.string();
}

/// The pendulum (examples/models/pendulum.yaml) on one cell of a 16-cell ring: a design takes
/// about 0.1 s. Its tube certifies for D = 1e-3 and 4e-3 per sample and not for 8e-3 (the
/// tightened phi constraint is empty), so the bisection below has a bracket to find. `d` is the
/// disturbance on both states.
std::string tinyProblem(double d) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", d);
  const std::string D = buf;
  return "name: envelope_tiny\n"
         "model: {file: " + std::string(TUBEWALK_SOURCE_DIR) + "/examples/models/pendulum.yaml}\n"
         "sample_time: 0.02\n"
         "discretization: {method: euler, substeps: 1}\n"
         "partition:\n  coordinate: phi\n  cells: 16\n  offset: 0.0\n  wrap: true\n  use: [0]\n"
         "  edges: {rate_bound: 1.0}\n"
         "bounds:\n"
         "  state_error: {phi: 0.3, phi_dot: 1.0}\n"
         "  input_limits: {tau: [-10.0, 10.0]}\n"
         "  input_error: {tau: 4.0}\n"
         "  disturbance: {phi: " + D + ", phi_dot: " + D + "}\n"
         "weights:\n  L: [10, 1]\n  R: [0.1]\n"
         "design:\n  sample_check: 0\n"
         "mpc:\n  horizon: 5\n";
}

constexpr double kBaseD = 1e-3;

/// The certification verdict of a design made without the study code.
bool certifiesDirectly(double d) {
  const graph::Problem p = graph::parseProblem(tinyProblem(d), "tiny direct");
  // artifact.certified(): the certification report (DesignResult::certified() is the LMI only).
  return designProblem(p).artifact.certified();
}

TEST(EnvelopeStudy, TubeAwareGainsAreChosenByTheirTubeBoundAndNeverBeatenByLmi9) {
  // Decision 130: of the certified contractions and the gains of (9) alone, the smallest nominal
  // minimal-RPI bound over ΔX wins; the option can therefore never give a larger bound than (9).
  const graph::Problem p = graph::parseProblem(tinyProblem(kBaseD), "tiny direct");
  const DesignResult dr = designProblem(p);
  ASSERT_TRUE(dr.certified());
  auto backend = makeCsdpBackend();
  const TubeGainResult tg = designTubeAwareLmi(p, dr.ldi, dr.lmi_nodes, dr.lmi_options, *backend);
  ASSERT_TRUE(std::isfinite(tg.lmi9_tube_ratio)) << tg.summary;
  EXPECT_GT(tg.lmi9_tube_ratio, 0.0);
  ASSERT_FALSE(tg.tried.empty());
  double best = std::numeric_limits<double>::infinity();
  for (const auto& t : tg.tried)
    if (t.certified) best = std::min(best, t.tube_ratio);
  EXPECT_TRUE(tg.design.certified()) << tg.summary;
  if (tg.found) {
    // The chosen contraction is the certified one with the smallest bound, below (9)'s.
    EXPECT_LT(best, tg.lmi9_tube_ratio) << tg.summary;
    for (const auto& t : tg.tried) {
      if (t.contraction == tg.contraction) {
        EXPECT_EQ(t.tube_ratio, best) << tg.summary;
      }
    }
  } else {
    EXPECT_GE(best, tg.lmi9_tube_ratio) << tg.summary;
  }
  EXPECT_NE(tg.summary.find("LMI (9) alone: certificate holds"), std::string::npos) << tg.summary;
}

TEST(EnvelopeStudy, ReaderErrorsNameFileLineFieldValueAndRule) {
  const std::string problem = writeFile("tiny.yaml", tinyProblem(kBaseD));
  struct Case {
    std::string text, field;
    int line;
  };
  const std::vector<Case> cases = {
      {"type: envelope\nproblem: tiny.yaml\ndisturbance: {lower: 2, upper: 1}\n", "disturbance.upper", 3},
      {"type: envelope\nproblem: tiny.yaml\nspeed: {lower: 0, upper: 1, log: true}\n", "speed.lower", 3},
      {"type: envelope\nproblem: tiny.yaml\ndisturbance: {lower: 0, upper: 1, tolerance: -1}\n",
       "disturbance.tolerance", 3},
      {"type: envelope\nproblem: tiny.yaml\ndisturbance: {lower: 0, upper: 1, step: 1}\n", "disturbance.step", 3},
      {"type: envelope\nproblem: tiny.yaml\ncells:\n  values: [8, 4]\n", "cells.values[1]", 4},
      {"type: envelope\nproblem: tiny.yaml\ncells:\n  values: [8, 16]\n  use: [-9, 0]\n", "cells.use", 5},
      // beyond int: refused before the cast (it was undefined behaviour, decision 144)
      {"type: envelope\nproblem: tiny.yaml\ncells:\n  values: [8, 16]\n  use: [-2147483649, 0]\n", "cells.use[0]", 5},
      {"type: envelope\nproblem: tiny.yaml\ncells:\n  values: [8, 16]\n  use: [0, 1e12]\n", "cells.use[1]", 5},
      {"type: envelope\nproblem: tiny.yaml\nspeed: {upper: 2}\n", "speed", 3},  // no jacobian_ranges.v_f
      {"type: envelope\nproblem: tiny.yaml\ndisturbance: {upper: 2}\ngrid:\n  - {parameter: design.tube_awar, values: [true]}\n",
       "grid[0].values[0]", 5},
      {"type: envelope\nproblem: tiny.yaml\ndisturbance: {upper: 2}\ngrid:\n  - {parameter: design.tube_aware, values: [maybe]}\n",
       "grid[0].values[0]", 5},
      {"type: envelope\nproblem: tiny.yaml\ndisturbance: {upper: 2}\ngrid:\n  - {parameter: sets.tube, values: [common, per_cell]}\n",
       "grid[0].values[1]", 5},  // a word value the problem reader refuses (decision 133)
      {"type: envelope\nproblem: tiny.yaml\ndisturbance: {upper: 2}\nbogus: 1\n", "bogus", 4},
      {"type: envelope\nproblem: tiny.yaml\ntitle: no search\n", "disturbance", 1},
      {"type: envelope\nproblem: tiny.yaml\ndisturbance: {upper: 2}\ntime_limit: -3\n", "time_limit", 4},
  };
  for (const auto& c : cases) {
    const std::string file = writeFile("bad.yaml", c.text);
    try {
      (void)loadEnvelopeStudy(file);
      ADD_FAILURE() << "no error for " << c.field << " in\n" << c.text;
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), c.field) << e.what();
      EXPECT_EQ(e.line(), c.line) << e.what();
      EXPECT_EQ(e.file(), file) << e.what();
      // FILE:LINE: field: value: rule
      const std::string prefix = file + ":" + std::to_string(c.line) + ": " + c.field + ": ";
      EXPECT_EQ(std::string(e.what()).rfind(prefix, 0), 0u) << e.what();
      EXPECT_FALSE(e.rule().empty());
    }
  }
  // A valid file loads; `type` dispatch sees it.
  const std::string ok = writeFile("ok.yaml", "type: envelope\nproblem: tiny.yaml\ndisturbance: {upper: 2}\n"
                                              "cells: {values: [16, 32], use: [-1, 0, 1]}\n"
                                              "grid:\n  - {parameter: design.tube_aware, values: [false, true]}\n");
  EXPECT_TRUE(isEnvelopeStudy(ok));
  const EnvelopeSpec s = loadEnvelopeStudy(ok);
  EXPECT_EQ(s.grid.size(), 1u);
  EXPECT_EQ(s.cells.use, (std::vector<int>{-1, 0, 1}));
  EXPECT_EQ(s.state_names, (std::vector<std::string>{"phi", "phi_dot"}));
  EXPECT_EQ(s.disturbance_keys.size(), 2u);
  // The ring's nodes {n - 1, 0, 1} for n = 32.
  const std::string text = envelopeProblemText(s, 1, EnvelopeSearchKind::kCells, 32);
  EXPECT_NE(text.find("use: [31, 0, 1]"), std::string::npos) << text;
  EXPECT_NE(text.find("tube_aware: true"), std::string::npos) << text;
  EXPECT_FALSE(isEnvelopeStudy(problem));
  // Word values (decision 133): sets.tube as a grid axis is written as a string.
  const std::string tubes = writeFile("tubes.yaml", "type: envelope\nproblem: tiny.yaml\ndisturbance: {upper: 2}\n"
                                                    "grid:\n  - {parameter: sets.tube, values: [common, per_node]}\n");
  const EnvelopeSpec st = loadEnvelopeStudy(tubes);
  ASSERT_EQ(st.grid.size(), 1u);
  EXPECT_EQ(st.grid[0].values, (std::vector<std::string>{"common", "per_node"}));
  const std::string tt = envelopeProblemText(st, 1, EnvelopeSearchKind::kDisturbance, 1.0);
  EXPECT_NE(tt.find("tube: per_node"), std::string::npos) << tt;
}

TEST(EnvelopeStudy, BisectionAgreesWithDirectDesignsAtTheBracketEnds) {
  (void)writeFile("tiny.yaml", tinyProblem(kBaseD));
  const double lower = 1.0, upper = 16.0, tol = 0.1;
  std::ostringstream st;
  st << "type: envelope\ntitle: tiny\nproblem: tiny.yaml\n"
     << "disturbance: {lower: " << lower << ", upper: " << upper << ", tolerance: " << tol << ", log: true}\n";
  const EnvelopeSpec spec = loadEnvelopeStudy(writeFile("tiny_envelope.yaml", st.str()));
  ASSERT_EQ(spec.disturbance_keys.size(), 2u);
  int calls = 0;
  const EnvelopeResult r = runEnvelopeStudy(spec, [&calls](int done, int total, const std::string&) {
    ++calls;
    EXPECT_LE(done, total);
  });
  EXPECT_GT(calls, 0);
  ASSERT_EQ(r.points.size(), 1u);
  ASSERT_EQ(r.points[0].searches.size(), 1u);
  const EnvelopeSearchResult& sr = r.points[0].searches[0];
  // The bracket is inside [lower, upper]: the lower end certifies, the upper end does not.
  ASSERT_TRUE(sr.found) << sr.reason;
  ASSERT_FALSE(std::isnan(sr.failed_value)) << "the upper end certifies: widen the test's bracket";
  EXPECT_LE(sr.failed_value / sr.certified_value, 1.0 + tol + 1e-12);
  EXPECT_FALSE(sr.reason.empty());
  EXPECT_EQ(static_cast<int>(r.evaluations.size()), sr.designs);
  // Direct designs, without the study code: certified at the reported scale, not at the failing
  // end nor above the reported scale by the tolerance.
  EXPECT_TRUE(certifiesDirectly(kBaseD * sr.certified_value)) << "scale " << sr.certified_value;
  EXPECT_FALSE(certifiesDirectly(kBaseD * sr.failed_value)) << "scale " << sr.failed_value;
  EXPECT_FALSE(certifiesDirectly(kBaseD * sr.certified_value * (1.0 + tol))) << "scale " << sr.certified_value;
  // Every evaluation carries what the table shows.
  for (const auto& e : r.evaluations) {
    EXPECT_TRUE(e.lmi_feasible);
    EXPECT_EQ(e.gains, "LMI (9)");
    EXPECT_TRUE(std::isfinite(e.rpi_ratio)) << e.value;
    if (e.certified) {
      EXPECT_TRUE(e.sets_feasible);
      EXPECT_EQ(e.tube_half_width.size(), 2u);
      EXPECT_LT(e.rpi_ratio, 1.0);
      EXPECT_TRUE(e.weakest.empty());
    } else {
      EXPECT_FALSE(e.reason.empty()) << e.value;
      EXPECT_FALSE(e.weakest.empty()) << e.value;
    }
  }
  // Outputs, and that they depend on the results only (same bytes from the same result).
  const fs::path out = testDir() / "out";
  const fs::path out2 = testDir() / "out2";
  const auto warnings = writeEnvelopeOutputs(r, out.string());
  (void)writeEnvelopeOutputs(r, out2.string());
  for (const char* f : {"envelope.csv", "envelope.md", "envelope_summary.csv", "envelope_timing.csv"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  auto slurp = [](const fs::path& p) {
    std::ifstream f(p);
    std::ostringstream ss;
    ss << f.rdbuf();
    return ss.str();
  };
  EXPECT_EQ(slurp(out / "envelope.csv"), slurp(out2 / "envelope.csv"));
  EXPECT_EQ(slurp(out / "envelope.md"), slurp(out2 / "envelope.md"));
  const std::string csv = slurp(out / "envelope.csv");
  EXPECT_EQ(csv.rfind("search,value,physical,reference_speed,certified,lmi_feasible,sets_computed,sets_feasible,lmi_margin,"
                      "gains,rpi_lower_ratio,tube_phi,tube_phi_dot,any_gains,any_gains_node,any_gains_iterations,weakest_link,reason\n", 0),
            0u)
      << csv;
  // One CSV row per design.
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), static_cast<long>(r.evaluations.size()) + 1);
  const std::string md = slurp(out / "envelope.md");
  EXPECT_NE(md.find("| disturbance | s = "), std::string::npos) << md;
  if (warnings.empty()) {
    EXPECT_TRUE(fs::exists(out / "envelope.png"));
  }
}

TEST(EnvelopeStudy, ReferenceSpeedIsTheJacobianRangeLessTheStateError) {
  // Decision 185: the speed search scales the Jacobian ranges of v_f, v_u, but a reference is kept
  // in jacobian_ranges ⊖ state_error, so the table says which speed a reference may fly. The
  // drone's 8-cell tube problem: ranges ±0.5 m/s, Δv 0.2 m/s on both. Scale 1: 0.3 m/s; scale
  // 0.4 (±0.2): the point 0; scale 0.2 (±0.1): no reference fits.
  const std::string study = writeFile("speed_ref.yaml", "type: envelope\nproblem: " + std::string(TUBEWALK_SOURCE_DIR) +
                                                            "/examples/problems/crazyflie_8cells_tube.yaml\n"
                                                            "speed: {lower: 0.2, upper: 1, tolerance: 0.1}\n");
  EnvelopeResult r;
  r.spec = loadEnvelopeStudy(study);
  for (double v : {1.0, 0.4, 0.2}) {
    EnvelopeEvaluation e;
    e.search = EnvelopeSearchKind::kSpeed;
    e.value = v;
    e.reason = "not designed (output test)";
    r.evaluations.push_back(e);
  }
  const fs::path out = testDir() / "out_speed_ref";
  (void)writeEnvelopeOutputs(r, out.string());
  std::ifstream f(out / "envelope.csv");
  std::string header, line;
  std::getline(f, header);
  ASSERT_EQ(header.rfind("search,value,physical,reference_speed,", 0), 0u) << header;
  std::vector<std::string> got;
  while (std::getline(f, line)) {
    std::stringstream ss(line);
    std::string cell;
    for (int k = 0; k < 4; ++k) std::getline(ss, cell, ',');
    got.push_back(cell);
  }
  EXPECT_EQ(got, (std::vector<std::string>{"0.3", "0", "none"}));
  std::ifstream md(out / "envelope.md");
  std::stringstream mds;
  mds << md.rdbuf();
  EXPECT_NE(mds.str().find("| speed | 0.2 | 0.1 | none | no |"), std::string::npos) << mds.str();
}

}  // namespace
}  // namespace tubewalk::design
