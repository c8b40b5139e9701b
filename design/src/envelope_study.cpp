#include "tubewalk/design/envelope_study.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>

#include "study_detail.hpp"
#include "tubewalk/core/budget.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/core/input_file.hpp"
#include "tubewalk/design/design.hpp"
#include "tubewalk/graph/problem.hpp"

namespace tubewalk::design {
namespace {

namespace fs = std::filesystem;
using namespace study_detail;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool isBoolText(const std::string& s) { return s == "true" || s == "false"; }
/// A plain word (letters, digits, '_', starting with a letter) other than true/false: the value of
/// a word option such as sets.tube (common | per_node); written as a string.
bool isWordText(const std::string& s) {
  if (s.empty() || !std::isalpha(static_cast<unsigned char>(s.front())) || isBoolText(s)) return false;
  return std::all_of(s.begin(), s.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

/// Writes a grid value (number text or true/false) at a dotted path, creating missing maps.
void setValue(YAML::Node n, const std::vector<std::string>& keys, std::size_t i, const std::string& text) {
  if (i + 1 == keys.size()) {
    if (isBoolText(text)) {
      n[keys[i]] = text == "true";
    } else if (isWordText(text)) {
      n[keys[i]] = text;
    } else {
      double v = 0.0;
      (void)core::parseDecimal(text, v);  // validated at load
      setPath(n, keys, i, v, false);
    }
    return;
  }
  setValue(n[keys[i]], keys, i + 1, text);
}

/// Cell ids of `use` for n cells (negative: n + id); throws InputError when one is out of range.
std::vector<int> resolveUse(const std::vector<int>& use, int n) {
  std::vector<int> out;
  for (int id : use) {
    const int r = id < 0 ? n + id : id;
    if (r < 0 || r >= n)
      throw InputError("cells.use", std::to_string(id),
                       "is outside the ring of " + std::to_string(n) + " cells (ids in [-n, n - 1])");
    if (std::find(out.begin(), out.end(), r) == out.end()) out.push_back(r);
  }
  return out;
}

int searchSteps(const EnvelopeScaleSearch& s) {
  double steps = 0.0;
  if (s.log) {
    steps = std::log(s.upper / s.lower) / std::log1p(s.tolerance);
  } else {
    steps = (s.upper - s.lower) / s.tolerance;
  }
  return 2 + static_cast<int>(std::ceil(std::log2(std::max(1.0, steps))));
}

std::string gridLabel(const EnvelopeSpec& spec, const std::vector<std::string>& values) {
  std::string label;
  for (std::size_t a = 0; a < spec.grid.size(); ++a) {
    if (a) label += ", ";
    label += spec.grid[a].parameter + "=" + values[a];
  }
  return label;
}

std::vector<std::string> pointValues(const EnvelopeSpec& spec, std::size_t p) {
  std::vector<std::size_t> idx(spec.grid.size());
  for (std::size_t a = spec.grid.size(); a-- > 0;) {
    idx[a] = p % spec.grid[a].values.size();
    p /= spec.grid[a].values.size();
  }
  std::vector<std::string> v;
  for (std::size_t a = 0; a < spec.grid.size(); ++a) v.push_back(spec.grid[a].values[idx[a]]);
  return v;
}

std::size_t gridCount(const EnvelopeSpec& spec) {
  std::size_t c = 1;
  for (const auto& a : spec.grid) c *= a.values.size();
  return c;
}

/// The problem document of one design and the physical value of the searched quantity.
YAML::Node envelopeDoc(const EnvelopeSpec& spec, const YAML::Node& base, std::size_t point, EnvelopeSearchKind kind,
                       double value) {
  YAML::Node doc = YAML::Clone(base);
  const auto values = pointValues(spec, point);
  for (std::size_t a = 0; a < spec.grid.size(); ++a) setValue(doc, splitPath(spec.grid[a].parameter), 0, values[a]);
  switch (kind) {
    case EnvelopeSearchKind::kDisturbance:
      for (const auto& k : spec.disturbance_keys) setPath(doc, splitPath(k), 0, value, true);
      break;
    case EnvelopeSearchKind::kSpeed:
      for (const char* k : {"bounds.jacobian_ranges.v_f", "bounds.jacobian_ranges.v_u"})
        setPath(doc, splitPath(k), 0, value, true);
      break;
    case EnvelopeSearchKind::kCells: {
      const int n = static_cast<int>(value);
      doc["partition"]["cells"] = n;
      if (!spec.cells.use.empty()) {
        YAML::Node use(YAML::NodeType::Sequence);
        for (int id : resolveUse(spec.cells.use, n)) use.push_back(id);
        use.SetStyle(YAML::EmitterStyle::Flow);
        doc["partition"]["use"] = use;
      }
      break;
    }
  }
  return doc;
}

std::string emit(const YAML::Node& doc) {
  YAML::Emitter out;
  out << doc;
  return std::string(out.c_str()) + "\n";
}

/// Largest |entry| of a number or interval node (0 when absent).
double maxAbs(const YAML::Node& n) {
  double m = 0.0;
  if (!n) return m;
  if (n.IsScalar()) return std::abs(n.as<double>());
  if (n.IsSequence())
    for (const auto& e : n) m = std::max(m, std::abs(e.as<double>()));
  if (n.IsMap())
    for (const auto& kv : n) m = std::max(m, maxAbs(kv.second));
  return m;
}

double physicalValue(const YAML::Node& doc, EnvelopeSearchKind kind, double value) {
  switch (kind) {
    case EnvelopeSearchKind::kDisturbance: return maxAbs(doc["bounds"]["disturbance"]);
    case EnvelopeSearchKind::kSpeed:
      return std::max(maxAbs(doc["bounds"]["jacobian_ranges"]["v_f"]), maxAbs(doc["bounds"]["jacobian_ranges"]["v_u"]));
    case EnvelopeSearchKind::kCells: return value;
  }
  return value;
}

/// The largest |v| a reference may fly on the speed search's keys (v_f, v_u): a reference is kept in
/// jacobian_ranges ⊖ state_error (docs/problem-format.md), so the searched Jacobian range is not the
/// flight speed. "" when the problem gives no such range (the reference is not bounded there),
/// "none" when a range leaves no room for a reference (narrower than 2 state_error: no mission).
std::string referenceSpeed(const YAML::Node& doc) {
  const YAML::Node ranges = doc["bounds"]["jacobian_ranges"];
  const YAML::Node errors = doc["bounds"]["state_error"];
  bool any = false;
  double speed = 0.0;
  for (const char* k : {"v_f", "v_u"}) {
    const YAML::Node r = ranges ? ranges[k] : YAML::Node();
    if (!r) continue;
    double lo = 0.0, hi = 0.0;
    if (r.IsScalar()) {
      hi = std::abs(r.as<double>());
      lo = -hi;
    } else if (r.IsSequence() && r.size() == 2) {
      lo = r[0].as<double>();
      hi = r[1].as<double>();
    } else {
      continue;
    }
    const double e = errors && errors[k] && errors[k].IsScalar() ? errors[k].as<double>() : 0.0;
    if (hi - e < lo + e) return "none";
    any = true;
    speed = std::max({speed, std::abs(lo + e), std::abs(hi - e)});
  }
  return any ? num(speed) : std::string();
}

/// The first sentence-like part of a reason (the table cell); the CSV keeps it whole.
std::string shortReason(const std::string& r) {
  std::string s = r;
  for (const char* cut : {". To move it", "; To move it", ". To change"}) {
    const auto k = s.find(cut);
    if (k != std::string::npos) s.resize(k);
  }
  for (char& c : s)
    if (c == '\n' || c == '|') c = ' ';
  if (s.size() > 220) s = s.substr(0, 217) + "...";
  return s;
}

std::string csvQuote(const std::string& s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += "\"\"";
    else if (c == '\n') q += ' ';
    else q += c;
  }
  return q + "\"";
}

std::string numOrEmpty(double v) { return std::isnan(v) ? std::string() : num(v); }
std::string numOrDash(double v) { return std::isnan(v) ? std::string("-") : num(v); }

EnvelopeScaleSearch readScaleSearch(const YAML::Node& n, const std::string& field, const std::string& path) {
  if (!n.IsMap()) throw InputError(field, "(not a mapping)", "must be {lower, upper, tolerance[, log]}", path, lineOf(n));
  for (const auto& kv : n) {
    const std::string k = readString(kv.first, field + " (key)", path);
    if (k != "lower" && k != "upper" && k != "tolerance" && k != "log")
      throw InputError(field + "." + k, "(key)", "unknown key; expected lower, upper, tolerance, log", path,
                       lineOf(kv.first));
  }
  EnvelopeScaleSearch s;
  s.enabled = true;
  if (n["log"]) {
    const std::string v = readString(n["log"], field + ".log", path);
    if (!isBoolText(v)) throw InputError(field + ".log", v, "must be true or false", path, lineOf(n["log"]));
    s.log = v == "true";
  }
  if (n["lower"]) s.lower = readNumber(n["lower"], field + ".lower", path);
  if (n["upper"]) s.upper = readNumber(n["upper"], field + ".upper", path);
  if (n["tolerance"]) s.tolerance = readNumber(n["tolerance"], field + ".tolerance", path);
  const int line_lo = lineOf(n["lower"] ? n["lower"] : n);
  const int line_up = lineOf(n["upper"] ? n["upper"] : n);
  const int line_tol = lineOf(n["tolerance"] ? n["tolerance"] : n);
  if (s.log ? !(s.lower > 0.0) : !(s.lower >= 0.0))
    throw InputError(field + ".lower", num(s.lower), s.log ? "must be > 0 (log: true)" : "must be >= 0", path, line_lo);
  if (!(s.upper > s.lower))
    throw InputError(field + ".upper", num(s.upper), "must be > " + field + ".lower (" + num(s.lower) + ")", path, line_up);
  if (!(s.tolerance > 0.0)) throw InputError(field + ".tolerance", num(s.tolerance), "must be > 0", path, line_tol);
  if (!s.log && s.tolerance < 1e-9 * (s.upper - s.lower))
    throw InputError(field + ".tolerance", num(s.tolerance), "must be >= 1e-9 * (upper - lower) (at most ~30 steps)",
                     path, line_tol);
  if (s.log && s.tolerance < 1e-9)
    throw InputError(field + ".tolerance", num(s.tolerance), "must be >= 1e-9 (relative, log: true)", path, line_tol);
  return s;
}

EnvelopeSpec loadChecked(const std::string& path) {
  const YAML::Node root = loadYaml(path, "study file");
  if (!root.IsMap()) throw InputError("(document)", "(not a mapping)", "a study file is a YAML mapping", path, 1);
  std::set<std::string> seen;
  for (const auto& kv : root) {
    const std::string k = readString(kv.first, "(key)", path);
    if (!seen.insert(k).second) throw InputError(k, "(key)", "duplicate key", path, lineOf(kv.first));
    if (k != "type" && k != "title" && k != "problem" && k != "grid" && k != "disturbance" && k != "speed" &&
        k != "cells" && k != "time_limit")
      throw InputError(k, "(key)",
                       "unknown key; expected type, title, problem, grid, disturbance, speed, cells, time_limit", path,
                       lineOf(kv.first));
  }
  if (!root["type"] || readString(root["type"], "type", path) != "envelope")
    throw InputError("type", root["type"] ? root["type"].Scalar() : "(missing)", "must be envelope", path,
                     root["type"] ? lineOf(root["type"]) : 1);
  EnvelopeSpec s;
  s.file = path;
  s.title = root["title"] ? readString(root["title"], "title", path) : fs::path(path).stem().string();
  if (!root["problem"] || !root["problem"].IsScalar())
    throw InputError("problem", "(missing)", "an envelope study needs the problem file it varies", path, 1);
  const fs::path pp(readString(root["problem"], "problem", path));
  s.problem_file = (pp.is_absolute() ? pp : fs::path(path).parent_path() / pp).lexically_normal().string();
  YAML::Node problem;
  std::string problem_text;
  try {
    problem_text = core::readInputFile(s.problem_file, "problem file");
    problem = loadYaml(s.problem_file, "problem file");
    const graph::Problem base = graph::parseProblem(problem_text, s.problem_file);
    s.state_names = base.model->stateNames();
  } catch (const InputError& e) {
    throw InputError("problem", s.problem_file, "is not a valid problem file (" + std::string(e.what()) + ")", path,
                     lineOf(root["problem"]));
  }
  if (root["time_limit"]) {
    s.design_time_limit = readNumber(root["time_limit"], "time_limit", path);
    if (!(s.design_time_limit >= 0.0))
      throw InputError("time_limit", num(s.design_time_limit), "must be >= 0 (seconds per design; 0: none)", path,
                       lineOf(root["time_limit"]));
  }
  if (root["disturbance"]) {
    s.disturbance = readScaleSearch(root["disturbance"], "disturbance", path);
    const YAML::Node d = findPath(problem, {"bounds", "disturbance"}, 0);
    if (!d || !d.IsMap() || d.size() == 0)
      throw InputError("disturbance", s.problem_file,
                       "the problem file has no bounds.disturbance mapping to scale", path, lineOf(root["disturbance"]));
    for (const auto& kv : d) {
      const std::string key = "bounds.disturbance." + kv.first.Scalar();
      checkPath(problem, key, "disturbance", path, lineOf(root["disturbance"]), true);
      s.disturbance_keys.push_back(key);
    }
  }
  if (root["speed"]) {
    s.speed = readScaleSearch(root["speed"], "speed", path);
    for (const char* k : {"bounds.jacobian_ranges.v_f", "bounds.jacobian_ranges.v_u"})
      checkPath(problem, k, "speed", path, lineOf(root["speed"]), true);
  }
  if (root["cells"]) {
    const YAML::Node c = root["cells"];
    if (!c.IsMap() || !c["values"])
      throw InputError("cells", "(entry)", "must be {values: [...], use: [...], all: false}", path, lineOf(c));
    for (const auto& kv : c) {
      const std::string k = readString(kv.first, "cells (key)", path);
      if (k != "values" && k != "use" && k != "all")
        throw InputError("cells." + k, "(key)", "unknown key; expected values, use, all", path, lineOf(kv.first));
    }
    checkPath(problem, "partition.cells", "cells", path, lineOf(c), false);
    s.cells.enabled = true;
    const YAML::Node vs = c["values"];
    if (!vs.IsSequence() || vs.size() == 0)
      throw InputError("cells.values", "(empty)", "must be a non-empty list of cell counts", path, lineOf(vs));
    for (std::size_t k = 0; k < vs.size(); ++k) {
      const std::string f = "cells.values[" + std::to_string(k) + "]";
      const double v = readNumber(vs[k], f, path);
      if (!(v >= 1 && v <= 100000 && std::floor(v) == v))
        throw InputError(f, num(v), "must be an integer in [1, 100000]", path, lineOf(vs[k]));
      if (!s.cells.values.empty() && !(static_cast<int>(v) > s.cells.values.back()))
        throw InputError(f, num(v), "must be larger than the previous count (ascending: coarse to fine)", path,
                         lineOf(vs[k]));
      s.cells.values.push_back(static_cast<int>(v));
    }
    if (c["use"]) {
      const YAML::Node us = c["use"];
      if (!us.IsSequence() || us.size() == 0)
        throw InputError("cells.use", "(empty)", "must be a non-empty list of cell ids (negative: counted from n)",
                         path, lineOf(us));
      for (std::size_t k = 0; k < us.size(); ++k) {
        const std::string f = "cells.use[" + std::to_string(k) + "]";
        const double v = readNumber(us[k], f, path);
        // Range before the cast (a double beyond int is undefined behaviour, found by the
        // campaign of decision 144); every count is at most 100000, so no id lies outside.
        if (!(std::floor(v) == v && std::abs(v) <= 100000))
          throw InputError(f, num(v), "must be an integer in [-100000, 100000] (a cell id; negative: counted from n)",
                           path, lineOf(us[k]));
        s.cells.use.push_back(static_cast<int>(v));
      }
      for (int n : s.cells.values) {
        try {
          (void)resolveUse(s.cells.use, n);
        } catch (const InputError& e) {
          throw InputError("cells.use", e.value(), e.rule(), path, lineOf(us));
        }
      }
    }
    if (c["all"]) {
      const std::string v = readString(c["all"], "cells.all", path);
      if (!isBoolText(v)) throw InputError("cells.all", v, "must be true or false", path, lineOf(c["all"]));
      s.cells.all = v == "true";
    }
  }
  if (!s.disturbance.enabled && !s.speed.enabled && !s.cells.enabled)
    throw InputError("disturbance", "(missing)", "an envelope study needs disturbance, speed or cells (or several)",
                     path, 1);
  if (root["grid"]) {
    const YAML::Node g = root["grid"];
    if (!g.IsSequence()) throw InputError("grid", "(not a list)", "must be a list of {parameter, values}", path, lineOf(g));
    double points = 1.0;
    for (std::size_t i = 0; i < g.size(); ++i) {
      const std::string f = "grid[" + std::to_string(i) + "]";
      const YAML::Node ax = g[i];
      if (!ax.IsMap() || !ax["parameter"] || !ax["values"])
        throw InputError(f, "(entry)", "needs keys parameter and values", path, lineOf(ax));
      EnvelopeAxis a;
      a.parameter = readString(ax["parameter"], f + ".parameter", path);
      const auto keys = splitPath(a.parameter);
      if (keys.empty() || std::any_of(keys.begin(), keys.end(), [](const std::string& k) { return k.empty(); }))
        throw InputError(f + ".parameter", a.parameter, "must be a dotted path such as design.tube_aware", path,
                         lineOf(ax["parameter"]));
      const YAML::Node vs = ax["values"];
      if (!vs.IsSequence() || vs.size() == 0)
        throw InputError(f + ".values", "(empty)", "must be a non-empty list of numbers, true/false or words (e.g. common, per_node)", path, lineOf(vs));
      for (std::size_t k = 0; k < vs.size(); ++k) {
        const std::string fv = f + ".values[" + std::to_string(k) + "]";
        if (vs[k].IsScalar() && vs[k].Tag() != "!" && (isBoolText(vs[k].Scalar()) || isWordText(vs[k].Scalar()))) {
          a.values.push_back(vs[k].Scalar());
        } else {
          (void)readNumber(vs[k], fv, path);
          a.values.push_back(vs[k].Scalar());
        }
        // The problem reader judges the value (an unknown key, a bool where a number belongs).
        YAML::Node doc = YAML::Clone(problem);
        setValue(doc, keys, 0, a.values.back());
        try {
          (void)graph::parseProblem(emit(doc), s.problem_file + " [" + a.parameter + "=" + a.values.back() + "]");
        } catch (const InputError& e) {
          throw InputError(fv, a.values.back(), "the problem file rejects it: " + std::string(e.what()), path,
                           lineOf(vs[k]));
        }
      }
      points *= static_cast<double>(a.values.size());
      s.grid.push_back(std::move(a));
    }
    if (points > 10000)
      throw InputError("grid", num(points) + " points", "an envelope study has at most 10000 grid points", path,
                       lineOf(g));
  }
  return s;
}

}  // namespace

std::string toString(EnvelopeSearchKind k) {
  switch (k) {
    case EnvelopeSearchKind::kDisturbance: return "disturbance";
    case EnvelopeSearchKind::kSpeed: return "speed";
    case EnvelopeSearchKind::kCells: return "cells";
  }
  return "disturbance";
}

bool isEnvelopeStudy(const std::string& path) {
  try {
    const YAML::Node root = YAML::LoadFile(path);
    return root.IsMap() && root["type"] && root["type"].IsScalar() && root["type"].Scalar() == "envelope";
  } catch (const std::exception&) {
    return false;
  }
}

EnvelopeSpec loadEnvelopeStudy(const std::string& path) {
  try {
    return loadChecked(path);
  } catch (const YAML::Exception& e) {  // a conversion the checks missed: still the user's file
    throw InputError("(study)", "invalid value", e.msg, path, e.mark.line >= 0 ? e.mark.line + 1 : 1);
  }
}

void makeEnvelopeQuick(EnvelopeSpec& spec) {
  for (auto& a : spec.grid)
    if (a.values.size() > 2) a.values = {a.values.front(), a.values.back()};
  for (EnvelopeScaleSearch* s : {&spec.disturbance, &spec.speed}) {
    if (!s->enabled) continue;
    if (s->log)
      s->tolerance = std::max(s->tolerance, std::sqrt(s->upper / s->lower) - 1.0 + 1e-9);  // one midpoint
    else
      s->tolerance = std::max(s->tolerance, (s->upper - s->lower) / 2.0 + 1e-12 * (s->upper - s->lower));
  }
  if (spec.cells.values.size() > 2) spec.cells.values = {spec.cells.values.front(), spec.cells.values.back()};
}

std::string envelopeProblemText(const EnvelopeSpec& spec, std::size_t point, EnvelopeSearchKind kind, double value) {
  const YAML::Node base = loadYaml(spec.problem_file, "problem file");
  return emit(envelopeDoc(spec, base, point, kind, value));
}

namespace {

EnvelopeEvaluation evaluateOn(const EnvelopeSpec& spec, const YAML::Node& base, std::size_t point,
                              EnvelopeSearchKind kind, double value) {
  const auto t0 = std::chrono::steady_clock::now();
  EnvelopeEvaluation e;
  e.point = point;
  e.search = kind;
  e.value = value;
  try {
    const YAML::Node doc = envelopeDoc(spec, base, point, kind, value);
    const std::string label = gridLabel(spec, pointValues(spec, point));
    const graph::Problem problem = graph::parseProblem(
        emit(doc), spec.problem_file + " [" + (label.empty() ? "" : label + ", ") + toString(kind) + "=" + num(value) + "]");
    DesignRunOptions run;
    run.compute_sets = true;
    run.diagnose = false;
    // A per-design budget (study time_limit) within what remains of the outer one (--time-limit).
    const core::Budget* outer = core::activeBudget();
    double lim = spec.design_time_limit;
    if (outer != nullptr && outer->limited()) {
      const double rem = std::max(1e-3, outer->limit() - outer->elapsed());
      if (!(lim > 0.0) || rem < lim) lim = rem;
    }
    std::optional<core::Budget> budget;
    std::optional<core::Budget::Scope> scope;
    if (lim > 0.0) {
      budget.emplace(lim);
      scope.emplace(*budget);
    }
    const DesignResult r = designProblem(problem, run);
    scope.reset();
    const auto& a = r.artifact;
    e.certified = a.certified();
    e.lmi_feasible = a.feasible;
    e.lmi_margin = a.certificate.worst_margin;
    e.gains = r.gains;
    e.sets_computed = r.sets_attempted && a.sets.computed;
    e.sets_feasible = e.sets_computed && a.sets.certified;
    e.rpi_ratio = r.rpi_lower_bound;
    if (r.rpi_box.dim() > 0) {
      for (Eigen::Index j = 0; j < r.rpi_box.dim(); ++j)
        e.tube_half_width.push_back(std::max(std::abs(r.rpi_box.lower[j]), std::abs(r.rpi_box.upper[j])));
    }
    if (r.rci_bound.status != RciBoundStatus::kNotRun) {
      e.any_gains = r.rci_bound.proved_empty() ? "ruled out" : "open";
      e.any_gains_node = r.rci_bound.empty_node;
      e.any_gains_iterations = r.rci_bound.iterations;
    }
    e.weakest = a.certification.weakest;
    if (!r.time_limit_stop.empty()) {
      e.reason = r.time_limit_stop;
    } else if (!a.feasible) {
      e.reason = "LMI (9) not certified (" + a.solver.name + " " + a.solver.status + ", worst margin " +
                 num(a.certificate.worst_margin) + ")";
    } else if (r.sets_attempted && !a.sets.certified) {
      e.reason = a.sets.message.empty() ? "tube sets " + r.sets_status : a.sets.message;
    } else if (!e.certified) {
      for (const auto& l : a.certification.links)
        if (l.name == a.certification.weakest) e.reason = l.name + ": " + l.method + " (" + l.detail + ")";
      if (e.reason.empty()) e.reason = "weakest link: " + a.certification.weakest;
    }
  } catch (const InputError& err) {
    e.reason = std::string("invalid problem: ") + err.what();
  } catch (const core::BudgetExceeded& err) {
    e.reason = std::string("stopped by the time limit: ") + err.what();
  }
  e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return e;
}

}  // namespace

EnvelopeEvaluation evaluateEnvelope(const EnvelopeSpec& spec, std::size_t point, EnvelopeSearchKind kind, double value) {
  const YAML::Node base = loadYaml(spec.problem_file, "problem file");
  return evaluateOn(spec, base, point, kind, value);
}

EnvelopeResult runEnvelopeStudy(const EnvelopeSpec& spec, const StudyProgress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  EnvelopeResult res;
  res.spec = spec;
  const YAML::Node base = loadYaml(spec.problem_file, "problem file");
  const std::size_t count = gridCount(spec);
  int per_point = 0;
  if (spec.disturbance.enabled) per_point += searchSteps(spec.disturbance);
  if (spec.speed.enabled) per_point += searchSteps(spec.speed);
  if (spec.cells.enabled) per_point += static_cast<int>(spec.cells.values.size());
  const int total = per_point * static_cast<int>(count);
  int done = 0;
  auto outOfTime = [] { return core::budgetExpired(); };
  for (std::size_t p = 0; p < count; ++p) {
    EnvelopePoint pt;
    pt.index = p;
    pt.values = pointValues(spec, p);
    const std::string label = gridLabel(spec, pt.values);
    const int done_at_start = done;
    auto eval = [&](EnvelopeSearchKind kind, double v) -> EnvelopeEvaluation {
      if (progress) progress(std::min(done, total), total, (label.empty() ? "" : label + " ") + toString(kind) + " " + num(v));
      EnvelopeEvaluation e = evaluateOn(spec, base, p, kind, v);
      ++done;
      if (progress)
        progress(std::min(done, total), total,
                 (label.empty() ? "" : label + " ") + toString(kind) + " " + num(v) + ": " +
                     (e.certified ? "certified" : e.lmi_feasible ? "LMI ok, not certified" : "LMI fails"));
      res.evaluations.push_back(e);
      return e;
    };
    auto scaleSearch = [&](EnvelopeSearchKind kind, const EnvelopeScaleSearch& s) {
      EnvelopeSearchResult sr;
      sr.search = kind;
      if (!res.stopped.empty()) {
        sr.reason = "not run: " + res.stopped;
        return sr;
      }
      const EnvelopeEvaluation hi = eval(kind, s.upper);
      ++sr.designs;
      if (hi.certified) {
        sr.found = true;
        sr.certified_value = s.upper;
        return sr;
      }
      if (outOfTime()) {
        sr.reason = "incomplete (time limit)";
        return sr;
      }
      const EnvelopeEvaluation lo_e = eval(kind, s.lower);
      ++sr.designs;
      if (!lo_e.certified) {
        sr.failed_value = s.lower;
        sr.reason = lo_e.reason;
        return sr;
      }
      double lo = s.lower, up = s.upper;
      std::string up_reason = hi.reason;
      auto wide = [&] { return s.log ? up / lo > 1.0 + s.tolerance : up - lo > s.tolerance; };
      while (wide() && !outOfTime()) {
        const double mid = s.log ? std::sqrt(lo * up) : 0.5 * (lo + up);
        const EnvelopeEvaluation e = eval(kind, mid);
        ++sr.designs;
        if (e.certified) {
          lo = mid;
        } else {
          up = mid;
          up_reason = e.reason;
        }
      }
      sr.found = true;
      sr.certified_value = lo;
      sr.failed_value = up;
      sr.reason = wide() ? "incomplete (time limit); at the upper end: " + up_reason : up_reason;
      return sr;
    };
    if (spec.disturbance.enabled) pt.searches.push_back(scaleSearch(EnvelopeSearchKind::kDisturbance, spec.disturbance));
    if (outOfTime() && res.stopped.empty()) res.stopped = "the time limit ran out";
    if (spec.speed.enabled) pt.searches.push_back(scaleSearch(EnvelopeSearchKind::kSpeed, spec.speed));
    if (outOfTime() && res.stopped.empty()) res.stopped = "the time limit ran out";
    if (spec.cells.enabled) {
      EnvelopeSearchResult sr;
      sr.search = EnvelopeSearchKind::kCells;
      if (!res.stopped.empty()) sr.reason = "not run: " + res.stopped;
      std::string last_fail;
      double last_fail_n = kNaN;
      for (std::size_t k = 0; k < spec.cells.values.size() && res.stopped.empty(); ++k) {
        const int n = spec.cells.values[k];
        const EnvelopeEvaluation e = eval(EnvelopeSearchKind::kCells, n);
        ++sr.designs;
        if (e.certified && !sr.found) {
          sr.found = true;
          sr.certified_value = n;
          sr.failed_value = last_fail_n;  // the next coarser count, which fails
          sr.reason = last_fail;
          if (!spec.cells.all) break;
        }
        if (!e.certified && !sr.found) {
          last_fail = e.reason;
          last_fail_n = n;
        }
        if (outOfTime()) {
          res.stopped = "the time limit ran out";
          if (!sr.found) sr.reason = "incomplete (time limit); last: " + last_fail;
          break;
        }
      }
      if (!sr.found && sr.reason.empty()) {
        sr.failed_value = last_fail_n;
        sr.reason = last_fail;
      }
      pt.searches.push_back(sr);
    }
    if (outOfTime() && res.stopped.empty()) res.stopped = "the time limit ran out";
    done = done_at_start + per_point;
    if (progress) progress(std::min(done, total), total, label.empty() ? "done" : label + " done");
    res.points.push_back(std::move(pt));
  }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

std::vector<std::string> writeEnvelopeOutputs(const EnvelopeResult& res, const std::string& dir) {
  std::vector<std::string> warnings;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError("--out", dir, "cannot create the directory: " + ec.message());
  const auto& s = res.spec;
  const auto& names = s.state_names;
  auto gridValues = [&](std::size_t point) { return pointValues(s, point); };
  // Per design, the physical value of the searched quantity and the reference speed, from its
  // problem document (made once for both tables; a document that cannot be made keeps the value).
  std::vector<double> phys(res.evaluations.size());
  std::vector<std::string> vref(res.evaluations.size());
  {
    const YAML::Node base = loadYaml(s.problem_file, "problem file");
    for (std::size_t k = 0; k < res.evaluations.size(); ++k) {
      const auto& e = res.evaluations[k];
      phys[k] = e.value;
      try {
        const YAML::Node doc = envelopeDoc(s, base, e.point, e.search, e.value);
        phys[k] = physicalValue(doc, e.search, e.value);
        vref[k] = referenceSpeed(doc);
      } catch (const std::exception&) {
      }
    }
  }
  // envelope.csv: one row per design, in the order run.
  {
    std::ofstream f(fs::path(dir) / "envelope.csv");
    if (!f) throw InputError("--out", dir, "cannot write envelope.csv");
    for (const auto& a : s.grid) f << a.parameter << ",";
    f << "search,value,physical,reference_speed,certified,lmi_feasible,sets_computed,sets_feasible,lmi_margin,gains,rpi_lower_ratio";
    for (const auto& nm : names) f << ",tube_" << nm;
    f << ",any_gains,any_gains_node,any_gains_iterations,weakest_link,reason\n";
    for (std::size_t k = 0; k < res.evaluations.size(); ++k) {
      const auto& e = res.evaluations[k];
      for (const auto& v : gridValues(e.point)) f << v << ",";
      f << toString(e.search) << "," << num(e.value) << "," << num(phys[k]) << "," << vref[k] << "," << (e.certified ? 1 : 0) << ","
        << (e.lmi_feasible ? 1 : 0) << "," << (e.sets_computed ? 1 : 0) << "," << (e.sets_feasible ? 1 : 0) << ","
        << num(e.lmi_margin) << "," << csvQuote(e.gains) << "," << numOrEmpty(e.rpi_ratio);
      for (std::size_t j = 0; j < names.size(); ++j)
        f << "," << (j < e.tube_half_width.size() ? num(e.tube_half_width[j]) : std::string());
      f << "," << e.any_gains << "," << (e.any_gains_node >= 0 ? std::to_string(e.any_gains_node) : std::string()) << ","
        << (e.any_gains.empty() ? std::string() : std::to_string(e.any_gains_iterations));
      f << "," << csvQuote(e.weakest) << "," << csvQuote(e.reason) << "\n";
    }
  }
  // envelope_summary.csv: one row per (grid point, search).
  {
    std::ofstream f(fs::path(dir) / "envelope_summary.csv");
    if (!f) throw InputError("--out", dir, "cannot write envelope_summary.csv");
    for (const auto& a : s.grid) f << a.parameter << ",";
    f << "search,found,certified_value,failed_value,designs,reason\n";
    for (const auto& p : res.points)
      for (const auto& sr : p.searches) {
        for (const auto& v : p.values) f << v << ",";
        f << toString(sr.search) << "," << (sr.found ? 1 : 0) << "," << numOrEmpty(sr.certified_value) << ","
          << numOrEmpty(sr.failed_value) << "," << sr.designs << "," << csvQuote(sr.reason) << "\n";
      }
  }
  // envelope_timing.csv: the wall times (the only output that differs between runs).
  {
    std::ofstream f(fs::path(dir) / "envelope_timing.csv");
    if (!f) throw InputError("--out", dir, "cannot write envelope_timing.csv");
    f << "design,point,search,value,seconds\n";
    for (std::size_t k = 0; k < res.evaluations.size(); ++k) {
      const auto& e = res.evaluations[k];
      f << k << "," << e.point << "," << toString(e.search) << "," << num(e.value) << "," << num(e.seconds) << "\n";
    }
    f << "total,,,," << num(res.seconds) << "\n";
  }
  // envelope.md
  {
    std::ofstream f(fs::path(dir) / "envelope.md");
    if (!f) throw InputError("--out", dir, "cannot write envelope.md");
    f << "# " << s.title << "\n\n";
    f << "Envelope study `" << s.file << "`, base problem `" << s.problem_file
      << "`. Every value is a full design: Jacobian polytopes, LMI (9) on CSDP, tube sets, certification report. "
         "*certified* is the report's verdict (every link proved); *LMI* the decrease certificate of (9); *sets* the "
         "tube sets (W, Z_x, tightening, X_f) certified.\n\n";
    auto describe = [&](const char* what, const EnvelopeScaleSearch& sc, const std::string& keys) {
      if (!sc.enabled) return;
      f << "- " << what << ": scale s of " << keys << " in [" << num(sc.lower) << ", " << num(sc.upper) << "], "
        << (sc.log ? "geometric bisection, relative tolerance " : "bisection, tolerance ") << num(sc.tolerance) << ".\n";
    };
    describe("disturbance", s.disturbance, "every entry of `bounds.disturbance`");
    describe("speed", s.speed, "`bounds.jacobian_ranges.v_f`, `v_u`");
    if (s.cells.enabled) {
      f << "- cells: `partition.cells` from {";
      for (std::size_t k = 0; k < s.cells.values.size(); ++k) f << (k ? ", " : "") << s.cells.values[k];
      f << "}, coarse to fine";
      if (!s.cells.use.empty()) {
        f << ", nodes `partition.use` = {";
        for (std::size_t k = 0; k < s.cells.use.size(); ++k) {
          const int id = s.cells.use[k];
          f << (k ? ", " : "") << (id < 0 ? "n" + std::to_string(id) : std::to_string(id));
        }
        f << "}";
      }
      f << (s.cells.all ? ", every count evaluated" : ", stopping at the first count that certifies") << ".\n";
    }
    if (s.design_time_limit > 0) f << "- at most " << num(s.design_time_limit) << " s per design (not certified when stopped).\n";
    f << "\n";
    if (!res.stopped.empty()) f << "**Stopped early: " << res.stopped << "; the searches marked incomplete are not final.**\n\n";
    f << "## Envelope\n\n|";
    for (const auto& a : s.grid) f << " `" << a.parameter << "` |";
    f << " search | certified at | fails at | designs | why it fails above |\n|";
    for (std::size_t k = 0; k < s.grid.size() + 5; ++k) f << "---|";
    f << "\n";
    for (const auto& p : res.points)
      for (const auto& sr : p.searches) {
        f << "|";
        for (const auto& v : p.values) f << " " << v << " |";
        const bool cells = sr.search == EnvelopeSearchKind::kCells;
        std::string at = sr.found ? num(sr.certified_value) : "none";
        if (!cells && sr.found) at = "s = " + at;
        std::string fails = numOrDash(sr.failed_value);
        if (!cells && !std::isnan(sr.failed_value)) fails = "s = " + fails;
        f << " " << toString(sr.search) << " | " << at << " | " << fails << " | " << sr.designs << " | "
          << shortReason(sr.reason) << " |\n";
      }
    f << "\n## Every design\n\nRPI/ΔX: the minimal-RPI lower bound over the worst coordinate (> 1: no tube fits). Z_x "
         "half-widths: the proved outer box of the tube (";
    for (std::size_t j = 0; j < names.size(); ++j) f << (j ? ", " : "") << names[j];
    f << "). *physical*: the largest |D| entry (disturbance), the largest |v| of the Jacobian ranges (speed), the cell "
         "count (cells). *reference |v|*: the largest speed a reference may fly, the Jacobian ranges of v_f, v_u less "
         "their state_error (*none*: no reference fits, no mission; - no range given). *any gains*: when the sets fail, the gain-independent bound (decision 148): *ruled out at node "
         "i* is a proof that no gains and no tube certify the point, *open* that the bound could not decide.\n\n|";
    for (const auto& a : s.grid) f << " `" << a.parameter << "` |";
    f << " search | value | physical | reference \\|v\\| | certified | LMI | gains | sets | RPI/ΔX | Z_x half-widths | any gains | weakest link: reason |\n|";
    for (std::size_t k = 0; k < s.grid.size() + 12; ++k) f << "---|";
    f << "\n";
    for (std::size_t k = 0; k < res.evaluations.size(); ++k) {
      const auto& e = res.evaluations[k];
      f << "|";
      for (const auto& v : gridValues(e.point)) f << " " << v << " |";
      std::string hw;
      for (double w : e.tube_half_width) hw += (hw.empty() ? "" : " ") + num(w);
      std::string why = e.certified ? "" : (e.weakest.empty() ? "" : e.weakest + ": ") + shortReason(e.reason);
      f << " " << toString(e.search) << " | " << num(e.value) << " | " << num(phys[k]) << " | "
        << (vref[k].empty() ? std::string("-") : vref[k]) << " | " << (e.certified ? "**yes**" : "no") << " | " << (e.lmi_feasible ? "yes" : "no") << " | " << e.gains << " | "
        << (e.sets_computed ? (e.sets_feasible ? "yes" : "no") : "-") << " | " << numOrDash(e.rpi_ratio) << " | "
        << (hw.empty() ? "-" : hw) << " | "
        << (e.any_gains.empty() ? std::string("-")
                                : e.any_gains == "ruled out" ? "ruled out at node " + std::to_string(e.any_gains_node)
                                                             : e.any_gains)
        << " | " << why << " |\n";
    }
    f << "\nFiles: `envelope.csv` (every design, whole reasons), `envelope_summary.csv`, plot `envelope.png`, wall "
         "times `envelope_timing.csv`.\n";
  }
  // Plot: per search a panel of the minimal-RPI ratio against the searched value; filled points
  // certified, open ones not; one series per grid point.
  {
    std::vector<EnvelopeSearchKind> kinds;
    if (s.disturbance.enabled) kinds.push_back(EnvelopeSearchKind::kDisturbance);
    if (s.speed.enabled) kinds.push_back(EnvelopeSearchKind::kSpeed);
    if (s.cells.enabled) kinds.push_back(EnvelopeSearchKind::kCells);
    const std::size_t count = gridCount(s);
    std::ofstream d(fs::path(dir) / "envelope_plot.dat");
    // Block (kind k, point p): index k * count + p; rows "value ratio certified", sorted by value.
    for (auto kind : kinds)
      for (std::size_t p = 0; p < count; ++p) {
        std::vector<const EnvelopeEvaluation*> rows;
        for (const auto& e : res.evaluations)
          if (e.search == kind && e.point == p) rows.push_back(&e);
        std::stable_sort(rows.begin(), rows.end(), [](auto* a, auto* b) { return a->value < b->value; });
        d << "# " << toString(kind) << " " << gridLabel(s, gridValues(p)) << "\n";
        if (rows.empty()) d << "NaN NaN 0\n";
        for (const auto* e : rows)
          d << num(e->value) << " " << (std::isnan(e->rpi_ratio) || e->rpi_ratio <= 0 ? std::string("NaN") : num(e->rpi_ratio))
            << " " << (e->certified ? 1 : 0) << "\n";
        d << "\n\n";
      }
    d.close();
    std::ostringstream g;
    const int w = 520 * static_cast<int>(kinds.size());
    g << "set terminal pngcairo size " << std::max(w, 600) << ",520 font 'sans,10'\n";
    g << "set output " << gpText("envelope.png") << "\n";
    // y range from the results, always showing the limit 1.
    double ylo = 0.5, yhi = 2.0;
    for (const auto& e : res.evaluations)
      if (std::isfinite(e.rpi_ratio) && e.rpi_ratio > 0) {
        ylo = std::min(ylo, e.rpi_ratio);
        yhi = std::max(yhi, e.rpi_ratio);
      }
    g << "set termoption noenhanced\nset grid\nset logscale y\nset key bottom right\n";
    g << "set yrange [" << num(ylo / 1.5) << ":" << num(yhi * 1.5) << "]\n";
    g << "set multiplot layout 1," << kinds.size() << " title " << gpText(s.title) << "\n";
    for (std::size_t k = 0; k < kinds.size(); ++k) {
      const auto kind = kinds[k];
      const EnvelopeScaleSearch* sc = kind == EnvelopeSearchKind::kDisturbance ? &s.disturbance
                                      : kind == EnvelopeSearchKind::kSpeed     ? &s.speed
                                                                               : nullptr;
      g << (sc != nullptr && sc->log ? "set logscale x\n" : "unset logscale x\n");
      g << "set xlabel " << gpText(kind == EnvelopeSearchKind::kDisturbance ? "disturbance scale (x bounds.disturbance)"
                                   : kind == EnvelopeSearchKind::kSpeed     ? "speed scale (x jacobian_ranges v_f, v_u)"
                                                                            : "partition.cells")
        << "\n";
      g << "set ylabel " << gpText("minimal-RPI lower bound / dX (worst coordinate)") << "\n";
      g << "plot 1 with lines lc rgb 'gray' dt 2 title 'no tube above 1'";
      for (std::size_t p = 0; p < count; ++p) {
        const std::size_t idx = k * count + p;
        const std::string t = s.grid.empty() ? toString(kind) : gridLabel(s, gridValues(p));
        g << ", " << gpText("envelope_plot.dat") << " index " << idx << " using 1:($3 > 0 ? $2 : 1/0) with points pt 7 ps 1.3 lc "
          << (p + 1) << " title " << gpText(t + " (certified)") << ", " << gpText("envelope_plot.dat") << " index " << idx
          << " using 1:($3 > 0 ? 1/0 : $2) with points pt 6 ps 1.3 lc " << (p + 1) << " title " << gpText(t + " (not)");
      }
      g << "\n";
    }
    g << "unset multiplot\n";
    std::ofstream(fs::path(dir) / "envelope.gp") << g.str();
    std::string quoted = "'";
    for (char ch : fs::absolute(dir).string()) quoted += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
    quoted += "'";
    FILE* pipe = popen(("cd " + quoted + " && gnuplot 2>/dev/null").c_str(), "w");
    if (pipe == nullptr) {
      warnings.push_back("gnuplot not available: envelope.png not written");
    } else {
      std::fputs(g.str().c_str(), pipe);
      const int rc = pclose(pipe);
      if (rc != 0) {
        warnings.push_back("gnuplot failed (exit " + std::to_string(rc) + "): envelope.png not written");
        std::error_code rm;
        fs::remove(fs::path(dir) / "envelope.png", rm);
      }
    }
  }
  return warnings;
}

}  // namespace tubewalk::design
