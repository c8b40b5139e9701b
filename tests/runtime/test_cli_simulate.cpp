// `tubewalk simulate` end to end: an LQR-based DESIGN.json and a hover REF.csv written here, the
// forward-flight example problem for the plant; the log has one row per sample and the drone
// recovers from a 0.2 m altitude offset. Bad input exits 2 with a one-line message.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <filesystem>
#include <vector>
#include <fstream>
#include <sstream>
#include <string>

#include "drone_fixture.hpp"
#include "tubewalk/core/design_artifact.hpp"
#include "tubewalk/core/reference.hpp"

namespace tubewalk::test {
namespace {

namespace fs = std::filesystem;

const std::string kCli = std::string(TUBEWALK_BINARY_DIR) + "/bin/tubewalk";
const std::string kProblem = std::string(TUBEWALK_SOURCE_DIR) + "/examples/problems/crazyflie_forward.yaml";

struct CliRun {
  int rc = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

CliRun runCli(const std::string& args, const fs::path& dir) {
  const fs::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string cmd = kCli + " simulate " + args + " >" + out.string() + " 2>" + err.string();
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

class CliSimulate : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(TUBEWALK_BINARY_DIR) / "test_output" / "cli_simulate";
    fs::create_directories(dir_);
    core::writeDesignArtifact(lqrArtifact(1, true, core::TerminalMode::kSet), (dir_ / "design.json").string());
    core::writeReference(hoverReference(100), (dir_ / "ref.csv").string());
  }
  fs::path dir_;
};

TEST_F(CliSimulate, WritesTheLogAndRecoversFromAnAltitudeOffset) {
  const std::string args = kProblem + " --design " + (dir_ / "design.json").string() + " --reference " +
                           (dir_ / "ref.csv").string() + " -o " + (dir_ / "log.csv").string() +
                           " --offset z=0.2 --extra-samples 300 --coriolis on --disturbance uniform --seed 3";
  const CliRun r = runCli(args, dir_);
  ASSERT_EQ(r.rc, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("simulated 400 samples"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("0 fallback"), std::string::npos) << r.out;
  std::ifstream log(dir_ / "log.csv");
  std::string line, last;
  int rows = -1;
  while (std::getline(log, line)) {
    ++rows;
    last = line;
  }
  EXPECT_EQ(rows, 400);
  // Last row: z (third column) back near 0.
  std::stringstream ss(last);
  std::string cell;
  std::getline(ss, cell, ',');
  std::getline(ss, cell, ',');
  std::getline(ss, cell, ',');
  EXPECT_LT(std::abs(std::stod(cell)), 0.01) << last;
  // Same seed, same log.
  const std::string args2 = kProblem + " --design " + (dir_ / "design.json").string() + " --reference " +
                            (dir_ / "ref.csv").string() + " -o " + (dir_ / "log2.csv").string() +
                            " --offset z=0.2 --extra-samples 300 --coriolis on --disturbance uniform --seed 3 -q";
  ASSERT_EQ(runCli(args2, dir_).rc, 0);
  // Solve times differ between runs; compare everything up to the solve-time column.
  const auto strip = [](const std::string& text) {  // every column but solve_time (wall clock)
    std::stringstream in(text), out;
    std::string l;
    long drop = -1;
    while (std::getline(in, l)) {
      std::vector<std::string> cells;
      std::stringstream ls(l);
      for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
      if (drop < 0) drop = std::find(cells.begin(), cells.end(), "solve_time") - cells.begin();
      for (std::size_t i = 0; i < cells.size(); ++i)
        if (static_cast<long>(i) != drop) out << cells[i] << ',';
      out << '\n';
    }
    return out.str();
  };
  EXPECT_EQ(strip(slurp(dir_ / "log.csv")), strip(slurp(dir_ / "log2.csv")));
}

TEST_F(CliSimulate, BadInputExitsTwoWithOneLine) {
  // Walk 0 -> 5: node 5 is not in the design.
  core::Reference bad = hoverReference(4);
  bad.node[2] = 5;
  core::writeReference(bad, (dir_ / "bad_ref.csv").string());
  const CliRun r = runCli(kProblem + " --design " + (dir_ / "design.json").string() + " --reference " +
                              (dir_ / "bad_ref.csv").string() + " -o " + (dir_ / "bad.csv").string(),
                          dir_);
  EXPECT_EQ(r.rc, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("sample 2"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("bad_ref.csv"), std::string::npos) << r.err;
  const CliRun o = runCli(kProblem + " --design " + (dir_ / "design.json").string() + " --reference " +
                              (dir_ / "ref.csv").string() + " -o " + (dir_ / "o.csv").string() + " --offset q=1",
                          dir_);
  EXPECT_EQ(o.rc, 2);
  EXPECT_NE(o.err.find("unknown state"), std::string::npos) << o.err;
}

}  // namespace
}  // namespace tubewalk::test
