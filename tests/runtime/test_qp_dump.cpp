// `tubewalk qp-dump` end to end: an LQR-based DESIGN.json and a hover REF.csv (as in
// test_cli_simulate.cpp), a 0.2 m altitude offset so that constraints are active, the QP of
// step K written to QP.json and read back (qp_json_reader.hpp). The stored solution meets the
// stored QP's KKT conditions to 1e-6 and Ipopt on the read-back QP finds the same x, u to 1e-6
// (max-abs relative to 1 + max |z|).
#include "drone_fixture.hpp"
#include "qp_ipopt_reference.hpp"
#include "qp_json_reader.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "tubewalk/core/design_artifact.hpp"
#include "tubewalk/core/reference.hpp"

namespace tubewalk::test {
namespace {

namespace fs = std::filesystem;

constexpr double kDumpKktTol = 1e-6;
constexpr double kDumpIpoptAgreement = 1e-6;

const std::string kCli = std::string(TUBEWALK_BINARY_DIR) + "/bin/tubewalk";
const std::string kProblem = std::string(TUBEWALK_SOURCE_DIR) + "/examples/problems/crazyflie_forward.yaml";

int runCli(const std::string& args, const fs::path& dir, std::string* err = nullptr) {
  const fs::path out = dir / "stdout.txt", errf = dir / "stderr.txt";
  const int status = std::system((kCli + " qp-dump " + args + " >" + out.string() + " 2>" + errf.string()).c_str());
  if (err) {
    std::ifstream f(errf);
    std::stringstream s;
    s << f.rdbuf();
    *err = s.str();
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

class CliQpDump : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(TUBEWALK_BINARY_DIR) / "test_output" / "cli_qp_dump";
    fs::create_directories(dir_);
    core::writeDesignArtifact(lqrArtifact(1, true, core::TerminalMode::kSet), (dir_ / "design.json").string());
    core::writeReference(hoverReference(60), (dir_ / "ref.csv").string());
  }
  std::string common() const {
    return kProblem + " --design " + (dir_ / "design.json").string() + " --reference " + (dir_ / "ref.csv").string();
  }
  fs::path dir_;
};

TEST_F(CliQpDump, StoredSolutionMeetsKktAndAgreesWithIpopt) {
  for (int step : {0, 7}) {
    const fs::path file = dir_ / ("qp_" + std::to_string(step) + ".json");
    std::string err;
    ASSERT_EQ(runCli(common() + " --step " + std::to_string(step) + " --offset z=0.2 -o " + file.string(), dir_, &err), 0)
        << err;
    const QpDump d = readQpDump(file.string());
    EXPECT_EQ(d.doc["source"]["step"].get<int>(), step);
    ASSERT_EQ(d.status, "solved") << "step " << step;
    ASSERT_EQ(d.point.z.size(), static_cast<std::size_t>(d.qp.n_vars));
    const int N = d.qp.horizon;
    EXPECT_EQ(d.qp.n_vars, 6 * (N + 1) + 2 * N + (d.doc["stage"]["terminal"] == "soft_equality" ? 6 : 0));
    EXPECT_EQ(d.doc["qp"]["variables"].size(), static_cast<std::size_t>(d.qp.n_vars));
    // The stored solution satisfies the stored QP's KKT conditions.
    const runtime::SparseKkt k = runtime::checkSparseKkt(d.qp, d.point);
    EXPECT_LE(k.worst(), kDumpKktTol) << "step " << step << ": stat " << k.stationarity << " primal " << k.primal
                                      << " sign " << k.dual_sign << " comp " << k.complementarity;
    // An independent solver on the read-back QP gives the same x, u.
    const IpoptQpResult ref = solveWithIpopt(d.qp);
    ASSERT_TRUE(ref.solved) << "Ipopt status " << ref.status;
    double diff = 0, scale = 0;
    for (int j = 0; j < d.qp.tOffset(); ++j) {
      diff = std::max(diff, std::abs(d.point.z[static_cast<std::size_t>(j)] - ref.z[static_cast<std::size_t>(j)]));
      scale = std::max(scale, std::abs(ref.z[static_cast<std::size_t>(j)]));
    }
    EXPECT_LE(diff / (1 + scale), kDumpIpoptAgreement) << "step " << step;
    // The altitude offset makes constraints active at step 0 (not a trivial unconstrained QP).
    if (step == 0) {
      double lam = 0;
      for (double v : d.point.mu) lam = std::max(lam, v);
      for (double v : d.point.lam_lo) lam = std::max(lam, v);
      for (double v : d.point.lam_hi) lam = std::max(lam, v);
      EXPECT_GT(lam, 1e-6) << "no active constraint at step 0";
    }
  }
}

TEST_F(CliQpDump, BadInputExitsTwo) {
  std::string err;
  EXPECT_EQ(runCli(common() + " --step 3 --offset q=1 -o " + (dir_ / "bad.json").string(), dir_, &err), 2);
  EXPECT_NE(err.find("unknown state"), std::string::npos) << err;
  EXPECT_EQ(runCli(common() + " --step -1 -o " + (dir_ / "bad.json").string(), dir_, &err), 2);
  EXPECT_EQ(runCli(common() + " --step 3 -o " + (dir_ / "no_such_dir" / "q.json").string(), dir_, &err), 2);
  EXPECT_NE(err.find("cannot be written"), std::string::npos) << err;
}

}  // namespace
}  // namespace tubewalk::test
