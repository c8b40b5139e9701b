// Feasibility studies: study-file validation, a small grid with bisection on the forward sector,
// and the three output files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "tubewalk/core/error.hpp"
#include "tubewalk/design/study.hpp"

namespace tubewalk::design {
namespace {

namespace fs = std::filesystem;

std::string writeStudy(const std::string& name, const std::string& text) {
  const fs::path dir = fs::path(TUBEWALK_BINARY_DIR) / "test_study";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p) << text;
  return p.string();
}

const std::string kProblem = std::string(TUBEWALK_SOURCE_DIR) + "/examples/studies/forward_sector.yaml";

TEST(Study, BadStudyFilesGiveClearErrors) {
  auto expectField = [](const std::string& text, const std::string& field) {
    try {
      (void)loadStudy(writeStudy("bad.yaml", text));
      ADD_FAILURE() << "no error for " << field;
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), field) << e.what();
      EXPECT_GT(e.line(), 0) << e.what();
    }
  };
  expectField("problem: " + kProblem + "\ngrid:\n  - {parameter: bounds.nothing.theta, values: [1]}\n",
              "grid[0].parameter");
  expectField("problem: " + kProblem + "\ngrid:\n  - {parameter: partition.cells, values: []}\n", "grid[0].values");
  expectField("problem: " + kProblem + "\ngrid:\n  - {parameter: partition.cells, values: [x]}\n",
              "grid[0].values[0]");
  expectField("problem: " + kProblem + "\nbisection: {parameters: [bounds.jacobian_ranges.v_f], lower: 2, upper: 1}\n",
              "bisection.upper");
  expectField("problem: " + kProblem + "\nbogus: 1\ngrid:\n  - {parameter: partition.cells, values: [1]}\n", "bogus");
}

TEST(Study, GridWithBisectionFindsTheCertifiedScale) {
  const auto spec = loadStudy(writeStudy("small.yaml", "title: small\nproblem: " + kProblem +
                                                            "\ngrid:\n  - {parameter: partition.cells, values: [3]}\n"
                                                            "bisection:\n  parameters: [bounds.jacobian_ranges.v_f, "
                                                            "bounds.jacobian_ranges.v_u]\n  lower: 0.5\n  upper: 2.5\n"
                                                            "  tolerance: 1.0\n"));
  int calls = 0;
  const auto r = runStudy(spec, [&calls](int done, int total, const std::string&) {
    ++calls;
    EXPECT_LE(done, total);
  });
  ASSERT_EQ(r.points.size(), 1u);
  const auto& p = r.points[0];
  EXPECT_TRUE(p.error.empty()) << p.error;
  // |v| ≤ 0.1 (scale 1) is certified for the forward sector (SPEC §4), so the bracket's lower
  // end 0.5 is certified and the result is at least 0.5.
  EXPECT_TRUE(p.feasible);
  ASSERT_FALSE(std::isnan(p.scale));
  EXPECT_GE(p.scale, 0.5);
  EXPECT_GT(p.worst_margin, 0.0);
  EXPECT_GT(calls, 0);
  const fs::path out = fs::path(TUBEWALK_BINARY_DIR) / "test_study" / "out";
  const auto warnings = writeStudyOutputs(r, out.string());
  EXPECT_TRUE(fs::exists(out / "study.csv"));
  EXPECT_TRUE(fs::exists(out / "study.md"));
  std::ifstream csv(out / "study.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_NE(header.find("certified_scale"), std::string::npos);
  if (warnings.empty()) {
    EXPECT_TRUE(fs::exists(out / "study.png"));
  }
}

}  // namespace
}  // namespace tubewalk::design
