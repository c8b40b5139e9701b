// Runs the `tubewalk` executable (build/bin/tubewalk) the way a user does.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

namespace {

struct CliRun {
  int rc = -1;
  std::string out;  // stdout (and stderr when merged)
};

CliRun run(const std::string& args, bool merge_stderr = false) {
  const std::string cmd = std::string("'") + TUBEWALK_CLI + "' " + args + (merge_stderr ? " 2>&1" : " 2>/dev/null");
  CliRun r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = ::pclose(p);
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string example(const std::string& name) {
  return std::string(TUBEWALK_SOURCE_DIR) + "/examples/problems/" + name;
}

std::string tempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("tubewalk_cli_" + std::to_string(::getpid()) + "_" + name)).string();
}

TEST(GraphCli, RingJsonHas8NodesAnd24NeighbourEdges) {
  const CliRun r = run("graph " + example("crazyflie_8cells.yaml") + " --json");
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("node_count").get<int>(), 8);
  EXPECT_EQ(j.at("edge_count").get<int>(), 24);
  ASSERT_EQ(j.at("nodes").size(), 8u);
  ASSERT_EQ(j.at("edges").size(), 24u);
  std::set<std::pair<int, int>> edges;
  for (const auto& e : j.at("edges")) edges.insert({e.at(0).get<int>(), e.at(1).get<int>()});
  std::set<std::pair<int, int>> want;
  for (int i = 0; i < 8; ++i)
    for (int d : {-1, 0, 1}) want.insert({i, (i + d + 8) % 8});
  EXPECT_EQ(edges, want);
  EXPECT_EQ(j.at("strongly_connected_components").size(), 1u);
  EXPECT_EQ(j.at("self_loop_count").get<int>(), 8);
}

TEST(GraphCli, ForwardJsonHas3NodesAnd7Edges) {
  const CliRun r = run("graph " + example("crazyflie_forward.yaml") + " --json");
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("node_count").get<int>(), 3);
  EXPECT_EQ(j.at("edge_count").get<int>(), 7);
  std::vector<int> ids;
  for (const auto& n : j.at("nodes")) ids.push_back(n.at("id").get<int>());
  EXPECT_EQ(ids, (std::vector<int>{0, 1, 7}));
  EXPECT_EQ(j.at("nodes").at(2).at("successors"), nlohmann::json({0, 7}));
}

TEST(GraphCli, TableAndDot) {
  const std::string dot = tempPath("fw.dot");
  const CliRun r = run("graph " + example("crazyflie_forward.yaml") + " --dot " + dot);
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("nodes: 3"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("edges: 7"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("strongly connected components: 1"), std::string::npos) << r.out;
  std::ifstream in(dot);
  std::stringstream s;
  s << in.rdbuf();
  EXPECT_NE(s.str().find("7->0"), std::string::npos) << s.str();
  std::filesystem::remove(dot);
}

TEST(GraphCli, BadProblemGivesOneErrorLineAndExit2) {
  const std::string bad = tempPath("bad.yaml");
  {
    std::ifstream in(example("crazyflie_forward.yaml"));
    std::stringstream s;
    s << in.rdbuf();
    std::string text = s.str();
    const std::string key = "  cells: 8\n";
    text.replace(text.find(key), key.size(), "  cells: -8\n");
    std::ofstream(bad) << text;
  }
  const CliRun r = run("graph " + bad, true);
  EXPECT_EQ(r.rc, 2);
  EXPECT_EQ(r.out, "error: " + bad + ":12: partition.cells: -8: must be an integer in [1, 4096]\n");
  std::filesystem::remove(bad);
  const CliRun missing = run("graph " + tempPath("missing.yaml"), true);
  EXPECT_EQ(missing.rc, 2);
  EXPECT_EQ(missing.out, "error: " + tempPath("missing.yaml") + ": cannot read problem file: no such file\n");
  EXPECT_EQ(run("graph", true).rc, 2);  // missing argument: CLI11 usage error
}

TEST(GraphCli, HelpAndVersion) {
  const CliRun h = run("--help");
  EXPECT_EQ(h.rc, 0);
  EXPECT_NE(h.out.find("graph"), std::string::npos);
  const CliRun v = run("--version");
  EXPECT_EQ(v.rc, 0);
  EXPECT_EQ(v.out.rfind("tubewalk ", 0), 0u) << v.out;
}

/// The `[Option Group: plant]` block of a subcommand's help, up to the next blank line.
std::string plantGroup(const std::string& help) {
  const auto at = help.find("[Option Group: plant]");
  if (at == std::string::npos) return "";
  const auto end = help.find("\n\n", at);
  return help.substr(at, end == std::string::npos ? std::string::npos : end - at);
}

TEST(GraphCli, SimulateAndQpDumpShareOnePlantOptionGroup) {
  // One registration (apps/cli_parse.hpp addPlantOptions): the same flags, checks and help text.
  const CliRun sim = run("simulate --help");
  const CliRun dump = run("qp-dump --help");
  ASSERT_EQ(sim.rc, 0);
  ASSERT_EQ(dump.rc, 0);
  const std::string g = plantGroup(sim.out);
  for (const char* flag : {"--coriolis", "--substeps", "--disturbance", "--seed"})
    EXPECT_NE(g.find(flag), std::string::npos) << flag << " not in the plant group:\n" << sim.out;
  EXPECT_EQ(g, plantGroup(dump.out));
  // The same checks: an out-of-range sub-step count and an unknown mode are usage errors of both.
  const std::string p = example("crazyflie_forward.yaml");
  const std::string out = tempPath("plant.out");
  for (const std::string bad : {"--substeps 0", "--disturbance gaussian", "--coriolis maybe"}) {
    const CliRun s = run("simulate " + p + " --design " + p + " --reference " + p + " -o " + out + " " + bad, true);
    const CliRun d = run("qp-dump " + p + " --step 1 -o " + out + " " + bad, true);
    EXPECT_NE(s.rc, 0) << bad;
    EXPECT_EQ(s.rc, d.rc) << bad << "\n" << s.out << d.out;
    const std::string flag = bad.substr(0, bad.find(' '));
    EXPECT_NE(s.out.find(flag), std::string::npos) << s.out;
    EXPECT_NE(d.out.find(flag), std::string::npos) << d.out;
  }
  std::filesystem::remove(out);
}

TEST(GraphCli, SimulateWarnsWhenAUserReferenceLeavesTheInputErrorBox) {
  // A tube design (sets.input_error T ± 0.05 N) and its planned reference; three samples of the
  // thrust moved 0.07 N off the node's u_center: simulate flies it and warns (decision 47).
  const std::string design = tempPath("tube_design.json");
  const std::string ref = tempPath("tube_ref.csv");
  const std::string bad = tempPath("tube_bad_ref.csv");
  const std::string log = tempPath("tube_log.csv");
  const std::string problem = example("crazyflie_forward_tube.yaml");
  ASSERT_EQ(run("design " + problem + " -o " + design).rc, 0);
  ASSERT_EQ(run("plan " + std::string(TUBEWALK_SOURCE_DIR) + "/examples/missions/crazyflie_forward.yaml --design " +
                design + " -o " + ref)
                .rc,
            0);
  const CliRun good = run("simulate " + problem + " --design " + design + " --reference " + ref + " -o " + log + " -q", true);
  EXPECT_EQ(good.rc, 0);
  EXPECT_EQ(good.out.find("warning"), std::string::npos) << good.out;
  {
    std::ifstream in(ref);
    std::ofstream out(bad);
    std::string line;
    std::getline(in, line);
    out << line << "\n";
    std::vector<std::string> cols;
    std::stringstream hs(line);
    for (std::string c; std::getline(hs, c, ',');) cols.push_back(c);
    const auto col = static_cast<std::size_t>(std::find(cols.begin(), cols.end(), "u_ref_T") - cols.begin());
    ASSERT_LT(col, cols.size());
    for (int k = 0; std::getline(in, line); ++k) {
      if (k >= 100 && k <= 102) {
        std::vector<std::string> f;
        std::stringstream ls(line);
        for (std::string c; std::getline(ls, c, ',');) f.push_back(c);
        std::ostringstream v;
        v.precision(17);
        v << std::stod(f[col]) + 0.07;
        f[col] = v.str();
        line.clear();
        for (std::size_t i = 0; i < f.size(); ++i) line += (i ? "," : "") + f[i];
      }
      out << line << "\n";
    }
  }
  const CliRun w = run("simulate " + problem + " --design " + design + " --reference " + bad + " -o " + log + " -q", true);
  EXPECT_EQ(w.rc, 0) << w.out;
  EXPECT_NE(w.out.find("warning: " + bad + ": sample 100 (node 0): input T = "), std::string::npos) << w.out;
  EXPECT_NE(w.out.find("bounds.input_error.T"), std::string::npos) << w.out;
  EXPECT_NE(w.out.find("(3 of "), std::string::npos) << w.out;
  for (const auto& f : {design, ref, bad, log}) std::filesystem::remove(f);
}

}  // namespace
