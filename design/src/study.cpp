#include "tubewalk/design/study.hpp"

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "tubewalk/core/assert.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/core/input_file.hpp"
#include "tubewalk/design/design.hpp"
#include "tubewalk/graph/problem.hpp"
#include "study_detail.hpp"

namespace tubewalk::design {
namespace fs = std::filesystem;

// Reader and output helpers shared with the envelope study (study_detail.hpp).
namespace study_detail {

/// A user string as a gnuplot single-quoted string: '' for ', control characters as spaces (a
/// title must not end the string and run gnuplot commands such as system()).
std::string gpText(const std::string& t) {
  std::string out = "'";
  for (char c : t) {
    if (c == '\'') out += "''";
    else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) out += ' ';
    else out += c;
  }
  return out + "'";
}

int lineOf(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

std::string num(double v) {
  std::ostringstream s;
  s << std::setprecision(6) << v;
  return s.str();
}

double readNumber(const YAML::Node& n, const std::string& field, const std::string& file) {
  if (!n.IsScalar()) throw InputError(field, "(not a number)", "must be a number", file, lineOf(n));
  if (n.Tag() == "!") throw InputError(field, n.Scalar(), "must be a number, not a quoted string", file, lineOf(n));
  double v = 0.0;
  if (auto rule = core::parseDecimal(n.Scalar(), v)) throw InputError(field, n.Scalar(), *rule, file, lineOf(n));
  // Same bound as the problem file (decision 76).
  if (std::abs(v) > 1e12) throw InputError(field, n.Scalar(), "must be within +-1e12", file, lineOf(n));
  return v;
}

std::string readString(const YAML::Node& n, const std::string& field, const std::string& file) {
  if (!n.IsScalar()) throw InputError(field, n.IsMap() ? "(mapping)" : "(list)", "must be a string", file, lineOf(n));
  return n.Scalar();
}

YAML::Node loadYaml(const std::string& path, const std::string& what) {
  const std::string text = core::readInputFile(path, what);
  core::checkYamlText(text, path);
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError("(document)", "malformed YAML", e.msg, path, e.mark.line >= 0 ? e.mark.line + 1 : 0);
  }
}

std::vector<std::string> splitPath(const std::string& p) {
  std::vector<std::string> out;
  std::stringstream ss(p);
  std::string k;
  while (std::getline(ss, k, '.')) out.push_back(k);
  return out;
}

/// Node at a dotted path of a map tree, or an invalid node. Recursion by value: a yaml-cpp node
/// must never be re-assigned (assignment writes through).
YAML::Node findPath(const YAML::Node& n, const std::vector<std::string>& keys, std::size_t i) {
  if (i == keys.size()) return n;
  if (!n.IsMap() || !n[keys[i]]) return YAML::Node(YAML::NodeType::Undefined);
  return findPath(n[keys[i]], keys, i + 1);
}

void setPath(YAML::Node n, const std::vector<std::string>& keys, std::size_t i, double value, bool scale) {
  if (i + 1 == keys.size()) {
    YAML::Node leaf = n[keys[i]];
    if (scale && leaf.IsSequence()) {
      for (std::size_t k = 0; k < leaf.size(); ++k) leaf[k] = leaf[k].as<double>() * value;
    } else if (scale) {
      leaf = leaf.as<double>() * value;
    } else if (std::floor(value) == value && std::abs(value) < 1e9) {
      leaf = static_cast<long long>(value);
    } else {
      leaf = value;
    }
    return;
  }
  setPath(n[keys[i]], keys, i + 1, value, scale);
}

void checkPath(const YAML::Node& problem, const std::string& path, const std::string& field, const std::string& file,
               int line, bool scalable) {
  const YAML::Node n = findPath(problem, splitPath(path), 0);
  if (!n)
    throw InputError(field, path, "is not a key of the problem file (give the full dotted path, e.g. bounds.state_error.theta)",
                     file, line);
  bool ok = n.IsScalar();
  if (scalable && n.IsSequence()) {
    ok = true;
    for (const auto& e : n) ok = ok && e.IsScalar();
  }
  if (ok) {
    try {
      if (n.IsScalar()) (void)n.as<double>();
      if (n.IsSequence())
        for (const auto& e : n) (void)e.as<double>();
    } catch (const YAML::Exception&) {
      ok = false;
    }
  }
  if (!ok)
    throw InputError(field, path, scalable ? "must name a number or an interval in the problem file" : "must name a number in the problem file",
                     file, line);
}

}  // namespace study_detail

namespace {

using namespace study_detail;

struct Evaluation {
  bool certified = false;
  double margin = 0.0;
  double objective = 0.0;
  int nodes = 0;
  int lmi_blocks = 0;
  std::vector<int> infeasible_nodes;
};

Evaluation evaluate(const YAML::Node& base, const StudySpec& spec, const std::vector<double>& values, double scale,
                    bool use_scale, bool diagnose, const std::string& label) {
  YAML::Node doc = YAML::Clone(base);
  for (std::size_t a = 0; a < spec.grid.size(); ++a) setPath(doc, splitPath(spec.grid[a].parameter), 0, values[a], false);
  if (use_scale)
    for (const auto& p : spec.bisection.parameters) setPath(doc, splitPath(p), 0, scale, true);
  YAML::Emitter out;
  out << doc;
  const graph::Problem problem = graph::parseProblem(out.c_str(), spec.problem_file + " [" + label + "]");
  DesignRunOptions run;
  run.compute_sets = false;
  run.diagnose = diagnose;
  run.sample_check = spec.sample_check;
  if (spec.common_q) run.common_q = true;
  const DesignResult r = designProblem(problem, run);
  Evaluation e;
  e.certified = r.certified();
  e.margin = r.artifact.certificate.worst_margin;
  e.objective = r.artifact.objective;
  e.nodes = static_cast<int>(r.artifact.nodes.size());
  e.lmi_blocks = r.size.lmi_blocks;
  e.infeasible_nodes = r.artifact.infeasible_nodes;
  return e;
}

int bisectionSteps(const StudySpec& s) {
  if (!s.has_bisection) return 1;
  const double w = s.bisection.upper - s.bisection.lower;
  return 2 + static_cast<int>(std::ceil(std::log2(std::max(1.0, w / s.bisection.tolerance))));
}

}  // namespace

StudySpec loadStudyChecked(const std::string& path);  // the checks; loadStudy adds the safety net

StudySpec loadStudy(const std::string& path) {
  try {
    return loadStudyChecked(path);
  } catch (const YAML::Exception& e) {  // a conversion the checks above missed: still the user's file
    throw InputError("(study)", "invalid value", e.msg, path, e.mark.line >= 0 ? e.mark.line + 1 : 1);
  }
}

StudySpec loadStudyChecked(const std::string& path) {
  const YAML::Node root = loadYaml(path, "study file");
  std::set<std::string> seen;
  for (const auto& kv : root) {
    const std::string k = readString(kv.first, "(key)", path);
    if (!seen.insert(k).second) throw InputError(k, "(key)", "duplicate key", path, lineOf(kv.first));
    if (k != "title" && k != "problem" && k != "grid" && k != "bisection" && k != "sample_check" && k != "common_q")
      throw InputError(k, "(key)", "unknown key; expected title, problem, grid, bisection, sample_check, common_q", path,
                       lineOf(kv.first));
  }
  StudySpec s;
  s.file = path;
  s.title = root["title"] ? readString(root["title"], "title", path) : fs::path(path).stem().string();
  if (!root["problem"] || !root["problem"].IsScalar())
    throw InputError("problem", "(missing)", "a study needs the problem file it varies", path, 1);
  const fs::path pp(readString(root["problem"], "problem", path));
  s.problem_file = (pp.is_absolute() ? pp : fs::path(path).parent_path() / pp).lexically_normal().string();
  YAML::Node problem;
  try {
    problem = loadYaml(s.problem_file, "problem file");
  } catch (const InputError& e) {
    throw InputError("problem", s.problem_file, "cannot be read as YAML (" + std::string(e.what()) + ")", path,
                     lineOf(root["problem"]));
  }
  if (root["sample_check"]) {
    const double v = readNumber(root["sample_check"], "sample_check", path);
    if (!(v >= 0 && v <= 1e8 && std::floor(v) == v))
      throw InputError("sample_check", num(v), "must be an integer in [0, 1e8]", path, lineOf(root["sample_check"]));
    s.sample_check = static_cast<int>(v);
  }
  if (root["common_q"]) {
    const std::string v = readString(root["common_q"], "common_q", path);
    if (v != "true" && v != "false")
      throw InputError("common_q", v, "must be true or false", path, lineOf(root["common_q"]));
    s.common_q = v == "true";
  }
  if (root["grid"]) {
    const YAML::Node g = root["grid"];
    if (!g.IsSequence()) throw InputError("grid", "(not a list)", "must be a list of {parameter, values}", path, lineOf(g));
    for (std::size_t i = 0; i < g.size(); ++i) {
      const std::string f = "grid[" + std::to_string(i) + "]";
      const YAML::Node ax = g[i];
      if (!ax.IsMap() || !ax["parameter"] || !ax["values"])
        throw InputError(f, "(entry)", "needs keys parameter and values", path, lineOf(ax));
      StudyAxis a;
      a.parameter = readString(ax["parameter"], f + ".parameter", path);
      checkPath(problem, a.parameter, f + ".parameter", path, lineOf(ax["parameter"]), false);
      const YAML::Node vs = ax["values"];
      if (!vs.IsSequence() || vs.size() == 0)
        throw InputError(f + ".values", "(empty)", "must be a non-empty list of numbers", path, lineOf(vs));
      for (std::size_t k = 0; k < vs.size(); ++k)
        a.values.push_back(readNumber(vs[k], f + ".values[" + std::to_string(k) + "]", path));
      s.grid.push_back(std::move(a));
    }
  }
  if (root["bisection"]) {
    const YAML::Node b = root["bisection"];
    if (!b.IsMap() || !b["parameters"])
      throw InputError("bisection", "(entry)", "needs parameters (and optionally lower, upper, tolerance)", path, lineOf(b));
    s.has_bisection = true;
    const YAML::Node ps = b["parameters"];
    if (ps.IsScalar()) {
      s.bisection.parameters.push_back(readString(ps, "bisection.parameters", path));
    } else if (ps.IsSequence() && ps.size() > 0) {
      for (const auto& p : ps) s.bisection.parameters.push_back(readString(p, "bisection.parameters", path));
    } else {
      throw InputError("bisection.parameters", "(empty)", "must name one or more problem-file values", path, lineOf(ps));
    }
    for (const auto& p : s.bisection.parameters) checkPath(problem, p, "bisection.parameters", path, lineOf(ps), true);
    if (b["lower"]) s.bisection.lower = readNumber(b["lower"], "bisection.lower", path);
    if (b["upper"]) s.bisection.upper = readNumber(b["upper"], "bisection.upper", path);
    if (b["tolerance"]) s.bisection.tolerance = readNumber(b["tolerance"], "bisection.tolerance", path);
    if (!(s.bisection.lower >= 0.0))
      throw InputError("bisection.lower", num(s.bisection.lower), "must be >= 0", path, lineOf(b));
    if (!(s.bisection.upper > s.bisection.lower))
      throw InputError("bisection.upper", num(s.bisection.upper), "must be > bisection.lower", path, lineOf(b));
    if (!(s.bisection.tolerance > 0.0))
      throw InputError("bisection.tolerance", num(s.bisection.tolerance), "must be > 0", path, lineOf(b));
  }
  {
    // The grid is a product of axes: bound the number of points (each one is a design).
    double points = 1.0;
    for (const auto& a : s.grid) points *= static_cast<double>(a.values.size());
    if (points > 100000)
      throw InputError("grid", num(points) + " points", "a study has at most 100000 grid points", path,
                       lineOf(root["grid"]));
    if (s.has_bisection && s.bisection.tolerance < 1e-9 * (s.bisection.upper - s.bisection.lower))
      throw InputError("bisection.tolerance", num(s.bisection.tolerance),
                       "must be >= 1e-9 * (upper - lower) (at most ~30 bisection steps)", path,
                       lineOf(root["bisection"]));
  }
  if (s.grid.empty() && !s.has_bisection)
    throw InputError("grid", "(missing)", "a study needs a grid, a bisection or both", path, 1);
  return s;
}

StudyShard StudyShard::parse(const std::string& text, const std::string& field) {
  const auto slash = text.find('/');
  StudyShard s;
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    std::size_t used = 0;
    s.index = std::stoi(text.substr(0, slash), &used);
    if (used != slash) throw std::invalid_argument("index");
    const std::string c = text.substr(slash + 1);
    s.count = std::stoi(c, &used);
    if (used != c.size()) throw std::invalid_argument("count");
  } catch (const std::exception&) {
    throw InputError(field, text, "must be i/n with integers 0 <= i < n (e.g. 2/4)");
  }
  if (!(s.count >= 1 && s.index >= 0 && s.index < s.count))
    throw InputError(field, text, "must be i/n with integers 0 <= i < n (e.g. 2/4)");
  return s;
}

StudyResult runStudy(const StudySpec& spec, const StudyProgress& progress, const StudyShard& shard) {
  const auto t0 = std::chrono::steady_clock::now();
  TUBEWALK_DEMAND(shard.count >= 1 && shard.index >= 0 && shard.index < shard.count, "runStudy: shard");
  StudyResult res;
  res.spec = spec;
  res.shard = shard;
  const YAML::Node base = YAML::LoadFile(spec.problem_file);
  std::size_t count = 1;
  for (const auto& a : spec.grid) count *= a.values.size();
  res.grid_points = count;
  const auto shard_count = static_cast<std::size_t>(shard.count);
  const auto shard_index = static_cast<std::size_t>(shard.index);
  const std::size_t mine = count / shard_count + (shard_index < count % shard_count ? 1 : 0);
  const int per_point = bisectionSteps(spec);
  const int total = static_cast<int>(mine) * per_point;
  int done = 0;
  for (std::size_t p = shard_index; p < count; p += shard_count) {
    const auto tp = std::chrono::steady_clock::now();
    StudyPoint pt;
    pt.index = p;
    std::size_t r = p;
    std::vector<std::size_t> idx(spec.grid.size());
    for (std::size_t a = spec.grid.size(); a-- > 0;) {
      idx[a] = r % spec.grid[a].values.size();
      r /= spec.grid[a].values.size();
    }
    std::string label;
    for (std::size_t a = 0; a < spec.grid.size(); ++a) {
      pt.values.push_back(spec.grid[a].values[idx[a]]);
      if (a) label += ", ";
      label += spec.grid[a].parameter;
      label += '=';
      label += num(pt.values.back());
    }
    const int done_at_start = done;
    auto step = [&](const std::string& what) {
      ++done;
      if (progress) {
        std::string l = label;
        if (!l.empty() && !what.empty()) l += ' ';
        l += what;
        progress(std::min(done, total), total, l);
      }
    };
    try {
      if (!spec.has_bisection) {
        const auto e = evaluate(base, spec, pt.values, 1.0, false, true, label);
        step("");
        pt.designs = 1;
        pt.feasible = e.certified;
        pt.scale = std::numeric_limits<double>::quiet_NaN();
        pt.worst_margin = e.margin;
        pt.objective = e.objective;
        pt.nodes = e.nodes;
        pt.lmi_blocks = e.lmi_blocks;
        pt.infeasible_nodes = e.infeasible_nodes;
      } else {
        const auto& b = spec.bisection;
        auto at = [&](double s) {
          ++pt.designs;
          const auto e = evaluate(base, spec, pt.values, s, true, false, label + ", scale=" + num(s));
          step("scale " + num(s));
          return e;
        };
        Evaluation best;
        const Evaluation hi = at(b.upper);
        if (hi.certified) {
          pt.scale = b.upper;
          best = hi;
        } else {
          const Evaluation lo_e = at(b.lower);
          if (!lo_e.certified) {
            pt.scale = std::numeric_limits<double>::quiet_NaN();
            best = lo_e;
          } else {
            double lo = b.lower, up = b.upper;
            best = lo_e;
            while (up - lo > b.tolerance) {
              const double mid = 0.5 * (lo + up);
              const Evaluation e = at(mid);
              if (e.certified) {
                lo = mid;
                best = e;
              } else {
                up = mid;
              }
            }
            pt.scale = lo;
          }
        }
        pt.feasible = best.certified;
        pt.worst_margin = best.margin;
        pt.objective = best.objective;
        pt.nodes = best.nodes;
        pt.lmi_blocks = best.lmi_blocks;
      }
    } catch (const InputError& e) {
      pt.error = e.what();
      pt.feasible = false;
      pt.scale = std::numeric_limits<double>::quiet_NaN();
    }
    done = done_at_start + per_point;
    if (progress) progress(done, total, label);
    pt.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - tp).count();
    res.points.push_back(std::move(pt));
  }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

std::vector<std::string> writeStudyOutputs(const StudyResult& res, const std::string& dir) {
  std::vector<std::string> warnings;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError("--out", dir, "cannot create the directory: " + ec.message());
  const auto& s = res.spec;
  const bool bis = s.has_bisection;
  auto scaleText = [](double v) { return std::isnan(v) ? std::string("none") : num(v); };
  auto ids = [](const std::vector<int>& v) {
    std::string t;
    for (int i : v) {
      if (!t.empty()) t += ' ';
      t += std::to_string(i);
    }
    return t;
  };
  // CSV
  {
    std::ofstream f(fs::path(dir) / "study.csv");
    if (!f) throw InputError("--out", dir, "cannot write study.csv");
    for (const auto& a : s.grid) f << a.parameter << ",";
    f << "feasible," << (bis ? "certified_scale," : "") << "worst_margin,objective,nodes,lmi_blocks,designs,"
      << "infeasible_nodes,error\n";
    for (const auto& p : res.points) {
      for (double v : p.values) f << num(v) << ",";
      f << (p.feasible ? 1 : 0) << ",";
      if (bis) f << (std::isnan(p.scale) ? std::string("") : num(p.scale)) << ",";
      f << num(p.worst_margin) << "," << num(p.objective) << "," << p.nodes << "," << p.lmi_blocks << "," << p.designs
        << "," << ids(p.infeasible_nodes) << ",\"" << p.error << "\"\n";
    }
  }
  // Wall times (the only part that differs between runs of the same study).
  {
    std::ofstream f(fs::path(dir) / "study_timing.csv");
    if (!f) throw InputError("--out", dir, "cannot write study_timing.csv");
    f << "point,designs,seconds\n";
    for (const auto& p : res.points) f << p.index << "," << p.designs << "," << num(p.seconds) << "\n";
    f << "total,," << num(res.seconds) << "\n";
  }
  // Markdown
  {
    std::ofstream f(fs::path(dir) / "study.md");
    if (!f) throw InputError("--out", dir, "cannot write study.md");
    f << "# " << s.title << "\n\n";
    f << "Study file `" << s.file << "`, base problem `" << s.problem_file << "`. Every point is a full design "
      << "(Jacobian polytopes, LMI (9) on CSDP, double-precision certificate) without tube sets";
    if (s.sample_check) f << ", " << s.sample_check << " Jacobian samples per node";
    f << ".\n\n";
    if (bis) {
      f << "Bisection: largest certified scale s ∈ [" << num(s.bisection.lower) << ", " << num(s.bisection.upper)
        << "] (tolerance " << num(s.bisection.tolerance) << ") of ";
      for (std::size_t k = 0; k < s.bisection.parameters.size(); ++k)
        f << (k ? ", " : "") << "`" << s.bisection.parameters[k] << "`";
      f << " (their problem-file values × s); `none`: not certified even at the lower end.\n\n";
    }
    f << "|";
    for (const auto& a : s.grid) f << " `" << a.parameter << "` |";
    f << " certified |" << (bis ? " largest scale |" : "") << " worst margin | nodes | LMI blocks | designs | notes |\n|";
    for (std::size_t k = 0; k < s.grid.size() + (bis ? 7 : 6); ++k) f << "---|";
    f << "\n";
    for (const auto& p : res.points) {
      f << "|";
      for (double v : p.values) f << " " << num(v) << " |";
      f << " " << (p.feasible ? "yes" : "no") << " |";
      if (bis) f << " " << scaleText(p.scale) << " |";
      std::string note = p.error;
      if (!p.infeasible_nodes.empty()) note = "infeasible nodes: " + ids(p.infeasible_nodes);
      f << " " << num(p.worst_margin) << " | " << p.nodes << " | " << p.lmi_blocks << " | " << p.designs << " | " << note
        << " |\n";
    }
    f << "\nPlot: `study.png`. Wall times: `study_timing.csv`.\n";
  }
  // Plot (gnuplot, pngcairo).
  {
    // The script names its files relative to DIR and gnuplot runs in DIR, so that the outputs do
    // not depend on where DIR is.
    const fs::path data = fs::path(dir) / "study_plot.dat";
    std::ofstream d(data);
    const std::size_t nx = s.grid.empty() ? 1 : s.grid[0].values.size();
    const std::size_t ny = s.grid.size() >= 2 ? res.points.size() / nx : 1;
    for (std::size_t j = 0; j < ny; ++j) {
      for (std::size_t i = 0; i < nx; ++i) {
        const auto& p = res.points[i * ny + j];
        const double x = s.grid.empty() ? 0.0 : p.values[0];
        // An invalid point (its values make the problem invalid) has no result: NaN, which gnuplot
        // leaves out, instead of a 0 that reads as "not certified".
        if (!p.error.empty()) {
          d << x << " NaN\n";
          continue;
        }
        const double y = bis ? (std::isnan(p.scale) ? 0.0 : p.scale) : (p.feasible ? 1.0 : 0.0);
        d << x << " " << y << "\n";
      }
      d << "\n\n";
    }
    d.close();
    std::ostringstream g;
    g << "set terminal pngcairo size 900,600 font 'sans,11'\n";
    g << "set output " << gpText("study.png") << "\n";
    g << "set title " << gpText(s.title) << "\n";
    g << "set xlabel " << gpText(s.grid.empty() ? std::string("") : s.grid[0].parameter) << "\n";
    g << "set ylabel '" << (bis ? "largest certified scale" : "certified (1) / not (0)") << "'\n";
    g << "set termoption noenhanced\nset grid\nset key outside right\nset yrange [0:*]\n";
    g << "plot ";
    for (std::size_t j = 0; j < ny; ++j) {
      std::string t = "certified";
      if (s.grid.size() >= 2) t = s.grid[1].parameter + " = " + num(res.points[j].values[1]);
      g << (j ? ", " : "") << gpText("study_plot.dat") << " index " << j << " using 1:2 with linespoints lw 2 pt 7 title "
        << gpText(t);
    }
    g << "\n";
    std::string quoted = "'";
    for (char ch : fs::absolute(dir).string()) quoted += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
    quoted += "'";
    FILE* pipe = popen(("cd " + quoted + " && gnuplot 2>/dev/null").c_str(), "w");
    if (pipe == nullptr) {
      warnings.push_back("gnuplot not available: study.png not written");
    } else {
      std::fputs(g.str().c_str(), pipe);
      const int rc = pclose(pipe);
      if (rc != 0) warnings.push_back("gnuplot failed (exit " + std::to_string(rc) + "): study.png not written");
    }
    std::ofstream(fs::path(dir) / "study.gp") << g.str();
  }
  return warnings;
}

namespace {

using json = nlohmann::json;

/// Doubles exactly (shortest round-trip form); non-finite values as strings.
json number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;
}
double number(const json& j) {
  if (j.is_string()) {
    const auto t = j.get<std::string>();
    if (t == "inf") return std::numeric_limits<double>::infinity();
    if (t == "-inf") return -std::numeric_limits<double>::infinity();
    return std::numeric_limits<double>::quiet_NaN();
  }
  return j.get<double>();
}

json specJson(const StudySpec& s) {
  json j;
  j["file"] = s.file;
  j["title"] = s.title;
  j["problem_file"] = s.problem_file;
  j["grid"] = json::array();
  for (const auto& a : s.grid) {
    json v = json::array();
    for (double x : a.values) v.push_back(number(x));
    j["grid"].push_back({{"parameter", a.parameter}, {"values", v}});
  }
  j["has_bisection"] = s.has_bisection;
  j["bisection"] = {{"parameters", s.bisection.parameters},
                    {"lower", number(s.bisection.lower)},
                    {"upper", number(s.bisection.upper)},
                    {"tolerance", number(s.bisection.tolerance)}};
  j["sample_check"] = s.sample_check;
  j["common_q"] = s.common_q;
  return j;
}

StudySpec specFromJson(const json& j) {
  StudySpec s;
  s.file = j.at("file").get<std::string>();
  s.title = j.at("title").get<std::string>();
  s.problem_file = j.at("problem_file").get<std::string>();
  for (const auto& a : j.at("grid")) {
    StudyAxis ax;
    ax.parameter = a.at("parameter").get<std::string>();
    for (const auto& v : a.at("values")) ax.values.push_back(number(v));
    s.grid.push_back(std::move(ax));
  }
  s.has_bisection = j.at("has_bisection").get<bool>();
  const json& b = j.at("bisection");
  s.bisection.parameters = b.at("parameters").get<std::vector<std::string>>();
  s.bisection.lower = number(b.at("lower"));
  s.bisection.upper = number(b.at("upper"));
  s.bisection.tolerance = number(b.at("tolerance"));
  s.sample_check = j.at("sample_check").get<int>();
  s.common_q = j.at("common_q").get<bool>();
  return s;
}

}  // namespace

void writeStudyShard(const StudyResult& r, const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError("--out", dir, "cannot create the directory: " + ec.message());
  json j;
  j["format"] = "tubewalk-study-shard-1";
  j["spec"] = specJson(r.spec);
  j["shard"] = {{"index", r.shard.index}, {"count", r.shard.count}};
  j["grid_points"] = r.grid_points;
  j["seconds"] = number(r.seconds);
  j["points"] = json::array();
  for (const auto& p : r.points) {
    json v = json::array();
    for (double x : p.values) v.push_back(number(x));
    j["points"].push_back({{"index", p.index},
                           {"values", v},
                           {"feasible", p.feasible},
                           {"scale", number(p.scale)},
                           {"worst_margin", number(p.worst_margin)},
                           {"objective", number(p.objective)},
                           {"nodes", p.nodes},
                           {"lmi_blocks", p.lmi_blocks},
                           {"designs", p.designs},
                           {"seconds", number(p.seconds)},
                           {"infeasible_nodes", p.infeasible_nodes},
                           {"error", p.error}});
  }
  const fs::path file = fs::path(dir) / "study_shard.json";
  std::ofstream f(file);
  if (!f) throw InputError("--out", dir, "cannot write study_shard.json");
  f << j.dump(1) << "\n";
}

StudyResult mergeStudyShards(const std::vector<std::string>& dirs) {
  if (dirs.empty()) throw InputError("study-merge", "(no directories)", "give the output directories of the shards");
  StudyResult out;
  json spec0;
  std::set<int> seen;
  std::map<std::size_t, StudyPoint> points;
  std::string first;
  for (const auto& d : dirs) {
    const std::string file = (fs::path(d) / "study_shard.json").string();
    std::ifstream f(file);
    if (!f) throw InputError("study-merge", file, "cannot be read (is it the --out directory of a `study --shard` run?)");
    json j;
    try {
      j = json::parse(f);
      if (j.at("format").get<std::string>() != "tubewalk-study-shard-1")
        throw InputError("study-merge", file, "is not a tubewalk study shard (format)");
      const int index = j.at("shard").at("index").get<int>();
      const int count = j.at("shard").at("count").get<int>();
      const auto grid_points = j.at("grid_points").get<std::size_t>();
      if (first.empty()) {
        first = file;
        spec0 = j.at("spec");
        out.spec = specFromJson(spec0);
        out.shard.count = count;
        out.grid_points = grid_points;
      } else if (j.at("spec") != spec0 || count != out.shard.count || grid_points != out.grid_points) {
        throw InputError("study-merge", file, "belongs to another study or another split than " + first);
      }
      if (!seen.insert(index).second) throw InputError("study-merge", file, "repeats shard " + std::to_string(index));
      out.seconds = std::max(out.seconds, number(j.at("seconds")));
      for (const auto& q : j.at("points")) {
        StudyPoint p;
        p.index = q.at("index").get<std::size_t>();
        for (const auto& v : q.at("values")) p.values.push_back(number(v));
        p.feasible = q.at("feasible").get<bool>();
        p.scale = number(q.at("scale"));
        p.worst_margin = number(q.at("worst_margin"));
        p.objective = number(q.at("objective"));
        p.nodes = q.at("nodes").get<int>();
        p.lmi_blocks = q.at("lmi_blocks").get<int>();
        p.designs = q.at("designs").get<int>();
        p.seconds = number(q.at("seconds"));
        p.infeasible_nodes = q.at("infeasible_nodes").get<std::vector<int>>();
        p.error = q.at("error").get<std::string>();
        if (p.index >= grid_points || p.index % static_cast<std::size_t>(count) != static_cast<std::size_t>(index))
          throw InputError("study-merge", file, "holds point " + std::to_string(p.index) + ", which is not of its shard");
        points.emplace(p.index, std::move(p));
      }
    } catch (const json::exception& e) {
      throw InputError("study-merge", file, std::string("is not a valid study shard: ") + e.what());
    }
  }
  for (int i = 0; i < out.shard.count; ++i)
    if (!seen.count(i))
      throw InputError("study-merge", "shard " + std::to_string(i) + "/" + std::to_string(out.shard.count),
                       "is missing (give the directories of all shards)");
  if (points.size() != out.grid_points)
    throw InputError("study-merge", std::to_string(points.size()) + " points",
                     "the shards must hold all " + std::to_string(out.grid_points) + " grid points");
  for (auto& [i, p] : points) out.points.push_back(std::move(p));
  out.shard = StudyShard{};
  return out;
}

}  // namespace tubewalk::design
