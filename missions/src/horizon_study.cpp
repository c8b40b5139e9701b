// Horizon study (issue 7 item 4): for N_H in a list, the tube MPC with the certified LMI terminal
// penalty against the same MPC with P = L and P = c·L, over Monte-Carlo flights: stability
// (convergence), constraint satisfaction and closed-loop cost.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <set>
#include <nlohmann/json.hpp>
#include <sstream>

#include "gnuplot.hpp"
#include "tubewalk/missions/mission_run.hpp"
#include "tubewalk/missions/progress.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/core/input_file.hpp"
#include "tubewalk/core/output_dir.hpp"

namespace tubewalk::missions {
namespace fs = std::filesystem;

namespace {

struct Penalty {
  std::string label;   ///< "lmi", "L", "10L"
  double factor = 0.0; ///< 0: the LMI P; else P = factor·L
};

struct HorizonStudy {
  std::string mission;
  std::vector<int> horizons;
  std::vector<Penalty> penalties;
  int runs = 20;
  std::uint64_t seed = 1;
  int extra_samples = 50;
  std::string terminal;  ///< override of mpc.terminal ("" = the design's)
  int threads = 0;
};

[[noreturn]] void fail(const std::string& file, const YAML::Node& n, const std::string& field, const std::string& value,
                       const std::string& rule) {
  throw InputError(field, value, rule, file, n.Mark().line >= 0 ? n.Mark().line + 1 : 0);
}

/// A scalar (not a list or mapping) of `field`.
std::string scalar(const std::string& file, const YAML::Node& n, const std::string& field) {
  if (!n.IsScalar()) fail(file, n, field, n.IsSequence() ? "(sequence)" : n.IsMap() ? "(mapping)" : "(null)", "must be a single value");
  return n.Scalar();
}

/// An integer in [lo, hi] written in decimal digits (no sign for lo >= 0, no fraction, no hex).
long long integer(const std::string& file, const YAML::Node& n, const std::string& field, long long lo, long long hi) {
  const std::string t = scalar(file, n, field);
  const std::string rule = "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  std::size_t i = (!t.empty() && t[0] == '-' && lo < 0) ? 1 : 0;
  if (i == t.size() || t.size() > 19) fail(file, n, field, t, rule);
  for (std::size_t k = i; k < t.size(); ++k)
    if (t[k] < '0' || t[k] > '9') fail(file, n, field, t, rule);
  long long v = 0;  // from_chars: beyond long long is an error code, not an exception (stoll threw: exit 1)
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc() || end != t.data() + t.size() || v < lo || v > hi) fail(file, n, field, t, rule);
  return v;
}

Penalty parsePenalty(const std::string& file, const YAML::Node& n) {
  const std::string s = scalar(file, n, "penalties");
  if (s == "lmi") return {"lmi", 0.0};
  if (s.size() >= 1 && s.back() == 'L') {
    const std::string num = s.substr(0, s.size() - 1);
    double f = 1.0;
    if (!num.empty()) {
      // The readers' number syntax (no hex, inf or nan), finite and positive.
      if (core::parseDecimal(num, f) || !std::isfinite(f) || !(f > 0.0) || f > 1e12)
        fail(file, n, "penalties", s, "must be lmi, L or <positive number>L (number in (0, 1e12], decimal)");
    }
    return {s, f};
  }
  fail(file, n, "penalties", s, "must be lmi, L or <positive number>L");
}

HorizonStudy loadStudy(const std::string& path) {
  YAML::Node root;
  try {
    // Regular file of bounded size, UTF-8 and bounded nesting before the YAML parser sees it.
    const std::string text = core::readInputFile(path, "study file");
    core::checkYamlText(text, path);
    root = YAML::Load(text);
  } catch (const YAML::BadFile&) {
    throw InputError("(document)", path, "cannot be read", path, 1);
  } catch (const YAML::ParserException& e) {
    throw InputError("(document)", "malformed YAML", e.msg, path, e.mark.line >= 0 ? e.mark.line + 1 : 1);
  }
  if (!root.IsMap())
    throw InputError("(document)", root.IsSequence() ? "(sequence)" : root.IsNull() ? "(null)" : "(scalar)",
                     "a study file must be a mapping", path, 1);
  HorizonStudy s;
  const std::string base = fs::path(path).parent_path().string();
  try {
    std::set<std::string> seen;
    for (const auto& kv : root) {
      const std::string key = scalar(path, kv.first, "(key)");
      const YAML::Node& v = kv.second;
      if (!seen.insert(key).second) fail(path, kv.first, key, "", "duplicate key");
      if (key == "type") {
        if (scalar(path, v, "type") != "horizon") fail(path, v, "type", v.Scalar(), "must be horizon");
      } else if (key == "name" || key == "description") {
        (void)scalar(path, v, key);
      } else if (key == "mission") {
        const std::string m = scalar(path, v, "mission");
        if (m.empty()) fail(path, v, "mission", "", "must name a mission file");
        s.mission = (fs::path(base) / m).lexically_normal().string();
        std::error_code ec;
        if (!fs::is_regular_file(s.mission, ec))
          fail(path, v, "mission", m, "must be a mission file (" + s.mission + " is not a readable regular file)");
      } else if (key == "horizons") {
        if (!v.IsSequence() || v.size() == 0) fail(path, v, "horizons", "", "must be a non-empty list of integers");
        if (v.size() > 50) fail(path, v, "horizons", std::to_string(v.size()) + " entries", "must have at most 50 entries");
        for (const auto& h : v) {
          const int N = static_cast<int>(integer(path, h, "horizons", 1, 50));
          if (std::find(s.horizons.begin(), s.horizons.end(), N) != s.horizons.end())
            fail(path, h, "horizons", std::to_string(N), "appears twice");
          s.horizons.push_back(N);
        }
      } else if (key == "penalties") {
        if (!v.IsSequence() || v.size() == 0) fail(path, v, "penalties", "", "must be a non-empty list");
        if (v.size() > 20) fail(path, v, "penalties", std::to_string(v.size()) + " entries", "must have at most 20 entries");
        for (const auto& p : v) {
          Penalty pen = parsePenalty(path, p);
          for (const Penalty& q : s.penalties)
            if (q.label == pen.label) fail(path, p, "penalties", pen.label, "appears twice");
          s.penalties.push_back(std::move(pen));
        }
      } else if (key == "runs") {
        s.runs = static_cast<int>(integer(path, v, "runs", 1, 100000));
      } else if (key == "seed") {
        s.seed = static_cast<std::uint64_t>(integer(path, v, "seed", 0, 9223372036854775807LL));
      } else if (key == "extra_samples") {
        s.extra_samples = static_cast<int>(integer(path, v, "extra_samples", 0, 100000));
      } else if (key == "terminal") {
        s.terminal = scalar(path, v, "terminal");
        try {
          (void)core::parseTerminalMode(s.terminal);
        } catch (const InputError& e) {
          fail(path, v, "terminal", s.terminal, e.rule());
        }
      } else if (key == "threads") {
        s.threads = static_cast<int>(integer(path, v, "threads", 0, 256));
      } else {
        fail(path, kv.first, key, "", "unknown key; known: type, name, description, mission, horizons, penalties, runs, "
                                      "seed, extra_samples, terminal, threads");
      }
    }
  } catch (const YAML::BadConversion& e) {
    throw InputError("(value)", "wrong type", e.msg, path, e.mark.line >= 0 ? e.mark.line + 1 : 1);
  } catch (const InputError& e) {
    if (!e.file().empty()) throw;
    throw e.at(path, 1);
  }
  if (s.mission.empty()) throw InputError("mission", "(missing)", "is required", path, 1);
  if (s.horizons.empty()) throw InputError("horizons", "(missing)", "is required", path, 1);
  if (s.penalties.empty()) s.penalties = {{"lmi", 0.0}, {"L", 1.0}, {"10L", 10.0}};
  return s;
}

std::string fmt(double v, const char* f = "%.4g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

}  // namespace

bool isHorizonStudy(const std::string& path) {
  try {
    const YAML::Node root = YAML::LoadFile(path);
    return root.IsMap() && root["type"] && root["type"].IsScalar() && root["type"].as<std::string>() == "horizon";
  } catch (const std::exception&) {
    return false;
  }
}

std::string checkHorizonStudy(const std::string& path) {
  const HorizonStudy st = loadStudy(path);
  (void)planning::loadMission(st.mission);
  return st.mission;
}

int runHorizonStudy(const std::string& study_path, const std::string& out_target, bool quiet, bool quick, std::ostream& out,
                    std::ostream& err, bool no_sets, const std::function<void(const std::string&)>& progress) {
  HorizonStudy st = loadStudy(study_path);
  if (quick) {  // ctest quick mode: first and last horizon, 2 flights each
    st.runs = std::min(st.runs, 2);
    if (st.horizons.size() > 2) st.horizons = {st.horizons.front(), st.horizons.back()};
    st.extra_samples = std::min(st.extra_samples, 10);
  }
  core::OutputDirectory od(out_target);  // written atomically, one writer at a time (decision 91)
  const std::string out_dir = od.path();

  PreparedMission p;
  PrepareOptions po;
  po.mission_path = st.mission;
  po.cache_dir = out_dir;
  po.cache_name = out_target;
  po.no_sets = no_sets;
  po.progress = [&](const std::string& s) {
    if (progress)
      progress(s);
    else if (!quiet)
      err << s << "\n";
  };
  std::string why;
  const int rc = prepareMission(po, p, &why);
  if (rc != 0) {
    err << "horizon study: " << why << "\n";
    od.commit();
    return rc;
  }

  struct Row {
    int N;
    std::string penalty;
    MonteCarloStats s;
  };
  std::vector<Row> rows;
  const int total = static_cast<int>(st.horizons.size() * st.penalties.size());
  ProgressBar bar(!quiet && !progress);
  int configs_done = 0;
  for (int N : st.horizons) {
    for (const Penalty& pen : st.penalties) {
      core::DesignArtifact d = p.design;
      d.mpc.horizon = N;
      if (!st.terminal.empty()) d.mpc.terminal = core::parseTerminalMode(st.terminal);
      if (pen.factor > 0.0)
        for (auto& nd : d.nodes) nd.P = pen.factor * nd.L;
      const int base = configs_done * st.runs;
      MonteCarloStats s = monteCarlo(p, d, st.runs, st.seed, st.extra_samples, st.threads, nullptr,
                                     [&](int k, int) {
        if (progress)
          progress("flights " + std::to_string(base + k) + "/" + std::to_string(total * st.runs) + " N_H " +
                   std::to_string(N) + ", " + pen.label);
        else
          bar.update(base + k, total * st.runs, "N_H " + std::to_string(N) + ", " + pen.label);
      });
      rows.push_back({N, pen.label, s});
      ++configs_done;
    }
  }

  bar.finish();
  std::ostringstream md, csv;
  const VectorXd bound = stateErrorBound(p);
  // Largest per-run max |Δx_i| / ΔX_i over all runs and states (> 1: a state constraint was left).
  const auto errorRatio = [&](const MonteCarloStats& s) {
    if (bound.size() != s.max_abs_error.size() || bound.size() == 0) return 0.0;
    return (s.max_abs_error.array() / bound.array()).maxCoeff();
  };
  md << "| N_H | terminal penalty | converged runs | max final \\|Δx_i\\|/ΔX_i | state violations | max \\|Δx_i\\|/ΔX_i "
        "| input saturations | tube exits | fallback | mean cost |\n"
     << "|---|---|---|---|---|---|---|---|---|---|\n";
  csv << "horizon,penalty,runs,converged,state_violations,input_violations,tube_exits,fallback,unusable,mean_cost,"
         "max_final_error_ratio,max_error_ratio\n";
  for (const Row& r : rows) {
    md << "| " << r.N << " | " << (r.penalty == "lmi" ? "LMI P_i" : "P = " + r.penalty) << " | " << r.s.converged << "/"
       << r.s.runs << " | " << fmt(r.s.max_final_error_ratio, "%.3g") << " | " << r.s.state_violations << " | "
       << fmt(errorRatio(r.s), "%.3g") << " | "
       << r.s.input_violations << " | " << r.s.tube_exits << " | " << r.s.fallback << " | " << fmt(r.s.mean_cost)
       << " |\n";
    csv << r.N << "," << r.penalty << "," << r.s.runs << "," << r.s.converged << "," << r.s.state_violations << ","
        << r.s.input_violations << "," << r.s.tube_exits << "," << r.s.fallback << "," << r.s.unusable << ","
        << fmt(r.s.mean_cost, "%.8g") << "," << fmt(r.s.max_final_error_ratio, "%.6g") << ","
        << fmt(errorRatio(r.s), "%.6g") << "\n";
  }
  std::ostringstream head;
  head << "# Horizon study\n\n";
  if (no_sets)
    head << "**Without tube sets (`--no-sets`): not certified.** The design has no Z_x, ΔX₋, ΔU₋ or X_f; "
            "every MPC runs with the untightened ΔX and U of the problem, x̄_0 = Δx and no terminal set, so the "
            "rows compare the terminal penalties only. Tube exits are not measured (no Z_x).\n\n";
  head << "Mission `" << st.mission << "`, design " << p.design_origin << " (LMI worst margin "
       << fmt(p.design.certificate.worst_margin) << "). " << st.runs << " Monte-Carlo flights per row, base seed "
       << st.seed << ": run r draws its initial error with seed " << st.seed << " + 7919 r ("
       << (no_sets || p.design.sets.rpi.rows() == 0 ? "uniform in 10 % of ΔX" : "uniform in Z_x ⊕ (X_f ∩ ΔX₋)")
       << ") and its disturbance with seed " << st.seed
       << " + r (even r uniform in D, odd r switching between vertices of D); every row flies the same runs. "
       << st.extra_samples << " hover samples after the reference; terminal mode "
       << core::toString(st.terminal.empty() ? p.design.mpc.terminal : core::parseTerminalMode(st.terminal))
       << ". Penalties: the certified LMI P_i, P = L_i, P = c·L_i. A run has converged when its final |Δx_i| ≤ 5 % of ΔX_i "
          "for every state (the disturbance floor of the slow absement iz is near that line); max final |Δx_i|/ΔX_i is "
          "the worst over runs and states at the last sample (≥ 1: the run ended outside ΔX); cost = mean over runs of "
          "Σ_k Δxᵀ L Δx + Δuᵀ R Δu.\n\n";
  {
    std::ofstream f(out_dir + "/horizon.md");
    f << head.str() << md.str() << "\n![horizon](horizon.png)\n";
    std::ofstream c(out_dir + "/horizon.csv");
    c << csv.str();
  }
  // Plot over N_H per penalty: worst max |Δx_i|/ΔX_i (constraint satisfaction: below 1), worst
  // final |Δx_i|/ΔX_i (stability) and the mean closed-loop cost.
  {
    std::ostringstream s;
    s << "set terminal pngcairo size 1500,450 enhanced font 'sans,10'\nset output " << gpQuote(out_dir + "/horizon.png")
      << "\nset datafile separator ','\nset grid\nset multiplot layout 1,3 title 'horizon study"
      << (no_sets ? " (--no-sets: untightened constraints, not certified)" : "") << "'\n";
    s << "set xlabel 'N_H'\nset logscale y\nset key top right\n";
    const std::pair<int, const char*> ratio_panels[] = {{12, "max |{/Symbol D}x_i|/{/Symbol D}X_i (worst run)"},
                                                        {11, "final |{/Symbol D}x_i|/{/Symbol D}X_i (worst run)"}};
    // Rows are ordered horizon-major: penalty i is every P-th data line from line 1 + i (line 0: header).
    const std::size_t P = st.penalties.size();
    const auto curves = [&](int col) {
      std::ostringstream c;
      for (std::size_t i = 0; i < P; ++i)
        c << ", " << gpQuote(out_dir + "/horizon.csv") << " every " << P << "::" << 1 + i << " using 1:" << col
          << " with linespoints lw 2 lc " << i + 1 << " title '" << st.penalties[i].label << "'";
      return c.str();
    };
    for (const auto& [col, label] : ratio_panels)
      s << "set ylabel '" << label << "'\nplot 1 with lines lc rgb 'red' dt 2 title 'bound'" << curves(col) << "\n";
    s << "set ylabel 'mean closed-loop cost'\nplot " << curves(10).substr(2);
    s << "\nunset multiplot\n";
    std::string e;
    if (!runGnuplot(s.str(), &e)) err << "warning: plot horizon.png: " << e << "\n";
  }
  od.commit();
  out << head.str() << md.str();
  out << "outputs in " << out_target << ": horizon.md horizon.csv horizon.png\n";
  return 0;
}

}  // namespace tubewalk::missions
