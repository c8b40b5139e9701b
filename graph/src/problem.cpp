// Problem file loader (docs/problem-format.md). yaml-cpp stays in this file.
#include "tubewalk/graph/problem.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <utility>

#include "tubewalk/core/angles.hpp"
#include "tubewalk/core/error.hpp"
#include "tubewalk/core/hash.hpp"
#include "tubewalk/core/input_file.hpp"
#include "tubewalk/core/model_registry.hpp"
#include "model_yaml.hpp"

namespace tubewalk::graph {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();
/// Largest magnitude of any number in a problem file (decision 76): far beyond any physical value
/// in SI units, small enough that sums, products with gains and squares stay finite.
constexpr double kMaxValue = 1e12;

std::string num(double v) {
  std::ostringstream s;
  s << std::setprecision(10) << v;
  return s.str();
}

std::string joinNames(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

/// A YAML node with its dotted field path and a 1-based line. A missing key has no mark in
/// yaml-cpp, so it carries the line of its parent.
struct Field {
  YAML::Node node;
  std::string path;
  int line = 1;
  const std::string* file = nullptr;

  Field(YAML::Node n, std::string p, int l, const std::string* f)
      : node(std::move(n)), path(std::move(p)), line(l), file(f) {}
  Field(const Field&) = default;
  // YAML::Node assignment writes through to the document (and throws for a missing key), so a
  // Field is never assigned, only constructed.
  Field& operator=(const Field&) = delete;

  [[nodiscard]] bool present() const { return node.IsDefined() && !node.IsNull(); }

  [[nodiscard]] std::string text() const {
    if (!node.IsDefined() || node.IsNull()) return "(missing)";
    if (node.IsScalar()) return node.Scalar();
    if (node.IsMap()) return "(mapping)";
    if (node.IsSequence()) return "(sequence)";
    return "(unknown)";
  }

  /// Field name in messages: the top level is "(document)".
  [[nodiscard]] std::string name() const { return path.empty() ? std::string("(document)") : path; }
  [[noreturn]] void fail(const std::string& rule) const { throw InputError(name(), text(), rule, *file, line); }
  [[noreturn]] void fail(const std::string& value, const std::string& rule) const {
    throw InputError(name(), value, rule, *file, line);
  }

  [[nodiscard]] Field child(const YAML::Node& n, const std::string& sub) const {
    Field f{n, path.empty() ? sub : path + "." + sub, line, file};
    if (n.IsDefined()) {
      const YAML::Mark m = n.Mark();
      if (!m.is_null() && m.line >= 0) f.line = m.line + 1;
    }
    return f;
  }

  /// Value of key `k` (a missing key keeps this field's line).
  [[nodiscard]] Field operator[](const std::string& k) const {
    const YAML::Node& cn = node;
    return child(cn[k], k);
  }

  [[nodiscard]] Field item(std::size_t i) const {
    const YAML::Node& cn = node;
    Field f = child(cn[i], "");
    f.path = path + "[" + std::to_string(i) + "]";
    return f;
  }

  void requireMap() const {
    if (!present()) fail("required mapping is missing");
    if (!node.IsMap()) fail("must be a mapping");
  }
  void requireSequence() const {
    if (!present()) fail("required list is missing");
    if (!node.IsSequence()) fail("must be a list");
  }

  /// Entries of a mapping: (key text, key line, value field). Rejects non-scalar and duplicate keys.
  [[nodiscard]] std::vector<std::pair<std::string, Field>> entries() const {
    requireMap();
    std::vector<std::pair<std::string, Field>> out;
    std::set<std::string> seen;
    for (auto it = node.begin(); it != node.end(); ++it) {
      Field key = child(it->first, "");
      key.path = path;
      if (!it->first.IsScalar()) key.fail("keys must be plain names");
      const std::string k = it->first.Scalar();
      Field value = child(it->second, k);
      value.line = key.line;  // report at the key's line
      if (!seen.insert(k).second) value.fail("duplicate key");
      out.emplace_back(k, value);
    }
    return out;
  }

  /// Fails on any key outside `allowed`.
  void checkKeys(const std::vector<std::string>& allowed) const {
    for (const auto& [k, v] : entries()) {
      if (std::find(allowed.begin(), allowed.end(), k) == allowed.end())
        v.fail("unknown key; allowed keys of " + (path.empty() ? std::string("the top level") : path) + ": " +
               joinNames(allowed));
    }
  }

  [[nodiscard]] std::string str() const {
    if (!present()) fail("required value is missing");
    if (!node.IsScalar()) fail("must be a string");
    return node.Scalar();
  }

  [[nodiscard]] double number() const {
    if (!present()) fail("required number is missing");
    if (!node.IsScalar()) fail("must be a number");
    if (node.Tag() == "!") fail("must be a number, not a quoted string");
    double v = 0.0;
    if (auto rule = core::parseDecimal(node.Scalar(), v)) fail(*rule);
    if (std::abs(v) > kMaxValue) fail("must be within +-1e12 (values are physical quantities in SI units)");
    return v;
  }

  [[nodiscard]] double number(double def) const { return present() ? number() : def; }

  /// Number with a range check; `lo_open`/`hi_open` make the ends strict.
  [[nodiscard]] double numberIn(double lo, double hi, bool lo_open, bool hi_open) const {
    const double v = number();
    const bool ok_lo = lo_open ? v > lo : v >= lo;
    const bool ok_hi = hi_open ? v < hi : v <= hi;
    if (!ok_lo || !ok_hi) {
      if (hi == kInf) fail(std::string("must be ") + (lo_open ? "> " : ">= ") + num(lo));
      fail("must be in " + std::string(lo_open ? "(" : "[") + num(lo) + ", " + num(hi) + (hi_open ? ")" : "]"));
    }
    return v;
  }

  [[nodiscard]] long long integer(long long lo, long long hi) const {
    if (!present()) fail("required integer is missing");
    if (!node.IsScalar()) fail("must be an integer");
    if (node.Tag() == "!") fail("must be an integer, not a quoted string");
    const std::string& s = node.Scalar();
    if (s.find_first_not_of("+-0123456789") != std::string::npos) fail("must be an integer");
    errno = 0;
    char* end = nullptr;
    const long long v = std::strtoll(s.c_str(), &end, 10);
    if (s.empty() || end == s.c_str() || *end != '\0') fail("must be an integer");
    if (errno == ERANGE || v < lo || v > hi) fail("must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v;
  }

  [[nodiscard]] int integer(int def, long long lo, long long hi) const {
    return present() ? static_cast<int>(integer(lo, hi)) : def;
  }

  [[nodiscard]] bool boolean() const {
    if (!present()) fail("required value is missing");
    if (!node.IsScalar()) fail("must be true or false");
    const std::string& s = node.Scalar();
    if (s == "true" || s == "True" || s == "TRUE") return true;
    if (s == "false" || s == "False" || s == "FALSE") return false;
    fail("must be true or false");
  }
  [[nodiscard]] bool boolean(bool def) const { return present() ? boolean() : def; }

  /// [lo, hi] with lo <= hi (or lo < hi when strict).
  [[nodiscard]] std::pair<double, double> interval(bool strict) const {
    requireSequence();
    if (node.size() != 2) fail(std::to_string(node.size()) + " values", "must be a list [lower, upper]");
    const double lo = item(0).number();
    const double hi = item(1).number();
    if (strict ? !(lo < hi) : !(lo <= hi))
      fail("[" + num(lo) + ", " + num(hi) + "]", strict ? "lower must be < upper" : "lower must be <= upper");
    return {lo, hi};
  }
};

int indexOf(const std::vector<std::string>& names, const std::string& n) {
  auto it = std::find(names.begin(), names.end(), n);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

/// Mapping {<name>: value} over `names`; calls `set(index, field)` for each entry; unknown names
/// fail; with `all`, every name must be present.
template <class F>
void forNamed(const Field& f, const std::vector<std::string>& names, const std::string& what, bool all, F set) {
  std::vector<bool> seen(names.size(), false);
  for (const auto& [k, v] : f.entries()) {
    const int i = indexOf(names, k);
    if (i < 0) v.fail("unknown " + what + "; known: " + joinNames(names));
    seen[static_cast<std::size_t>(i)] = true;
    set(i, v);
  }
  if (all)
    for (std::size_t i = 0; i < names.size(); ++i)
      if (!seen[i]) f.fail(names[i] + " is missing", "must give every " + what + " (" + joinNames(names) + ")");
}

/// A weight: a list of n diagonal entries or an n×n nested list; symmetric positive definite.
MatrixXd readWeight(const Field& f, int n) {
  f.requireSequence();
  MatrixXd W;
  const std::size_t sz = f.node.size();
  const bool nested = sz > 0 && f.node[0].IsSequence();
  if (sz != static_cast<std::size_t>(n))
    f.fail(std::to_string(sz) + " entries", "must have " + std::to_string(n) + " diagonal entries or " +
                                                std::to_string(n) + " rows of " + std::to_string(n));
  if (!nested) {
    W = MatrixXd::Zero(n, n);
    for (int i = 0; i < n; ++i) W(i, i) = f.item(static_cast<std::size_t>(i)).number();
  } else {
    W.resize(n, n);
    for (int i = 0; i < n; ++i) {
      const Field row = f.item(static_cast<std::size_t>(i));
      row.requireSequence();
      if (row.node.size() != static_cast<std::size_t>(n))
        row.fail(std::to_string(row.node.size()) + " entries", "each row must have " + std::to_string(n) + " entries");
      for (int j = 0; j < n; ++j) W(i, j) = row.item(static_cast<std::size_t>(j)).number();
    }
  }
  const double scale = std::max(1.0, W.cwiseAbs().maxCoeff());
  if ((W - W.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) f.fail("(matrix)", "must be symmetric");
  const Eigen::SelfAdjointEigenSolver<MatrixXd> es(W, Eigen::EigenvaluesOnly);
  const double lmin = es.eigenvalues().minCoeff();
  if (!(lmin > 1e-12 * scale))
    f.fail("min eigenvalue " + num(lmin), "must be symmetric positive definite");
  return W;
}

/// Reads a vector by name (all names required), each value > 0.
VectorXd readPositiveByName(const Field& f, const std::vector<std::string>& names, const std::string& what) {
  VectorXd v(static_cast<Index>(names.size()));
  forNamed(f, names, what, true, [&](int i, const Field& e) { v[i] = e.numberIn(0.0, kInf, true, false); });
  return v;
}

template <class Enum>
Enum readChoice(const Field& f, const std::vector<std::pair<std::string, Enum>>& choices, Enum def) {
  if (!f.present()) return def;
  const std::string s = f.str();
  std::vector<std::string> names;
  for (const auto& [n, e] : choices) {
    if (n == s) return e;
    names.push_back(n);
  }
  f.fail("must be one of " + joinNames(names));
}

struct PartitionSpec {
  CoordinatePartition coord;
  std::vector<int> use;
  bool rate = false;
  double rate_bound = 0.0;
  int rate_line = 0;
  std::vector<std::pair<int, int>> edges;
};

PartitionSpec readPartition(const Field& p, const core::ContinuousModel& model, double sample_time) {
  p.requireMap();
  p.checkKeys({"coordinate", "cells", "boundaries", "range", "offset", "wrap", "use", "centers", "edges"});
  PartitionSpec ps;
  const auto names = model.stateNames();
  const Field fc = p["coordinate"];
  const std::string cname = fc.str();
  const int s = indexOf(names, cname);
  if (s < 0) fc.fail("unknown state; known: " + joinNames(names));
  ps.coord.state = s;
  ps.coord.wrap = p["wrap"].boolean(model.states()[static_cast<std::size_t>(s)].angle);
  // Scheduling coordinates are physical values: bounded so that sums of boundaries, offsets and
  // centres stay finite (decision 76).
  constexpr double kMaxCoord = 1e9;
  const double offset = p["offset"].present() ? p["offset"].numberIn(-kMaxCoord, kMaxCoord, false, false) : 0.0;

  const Field fcells = p["cells"];
  const Field fb = p["boundaries"];
  const Field fr = p["range"];
  if (fcells.present() == fb.present()) p.fail("give exactly one of cells or boundaries");
  auto& b = ps.coord.boundaries;
  if (fcells.present()) {
    const int n = static_cast<int>(fcells.integer(1, 4096));
    if (ps.coord.wrap) {
      if (fr.present()) fr.fail("range is only for non-wrapped coordinates (a wrapped partition spans 2*pi)");
      const double w = kTwoPi / n;
      for (int i = 0; i <= n; ++i) b.push_back(offset - 0.5 * w + i * w);
    } else {
      if (!fr.present()) fr.fail("required for cells: N on a non-wrapped coordinate: [lower, upper]");
      const auto [lo, hi] = fr.interval(true);
      if (std::abs(lo) > kMaxCoord || std::abs(hi) > kMaxCoord)
        fr.fail("[" + num(lo) + ", " + num(hi) + "]", "must lie within +-1e9");
      for (int i = 0; i <= n; ++i) b.push_back(offset + lo + (hi - lo) * i / n);
    }
  } else {
    if (fr.present()) fr.fail("range is only used with cells: N");
    fb.requireSequence();
    if (fb.node.size() < 2) fb.fail(std::to_string(fb.node.size()) + " values", "needs at least 2 boundaries");
    if (fb.node.size() > 4097) fb.fail(std::to_string(fb.node.size()) + " values", "at most 4097 boundaries");
    for (std::size_t i = 0; i < fb.node.size(); ++i) {
      const Field e = fb.item(i);
      const double v = e.numberIn(-kMaxCoord, kMaxCoord, false, false) + offset;
      if (!b.empty() && !(v > b.back())) e.fail("boundaries must be strictly increasing");
      b.push_back(v);
    }
    if (ps.coord.wrap) {
      const double span = b.back() - b.front();
      if (std::abs(span - kTwoPi) > 1e-6) fb.fail("span " + num(span), "a wrapped partition must span exactly 2*pi (within 1e-6)");
      b.back() = b.front() + kTwoPi;
    }
  }
  const int ncell = ps.coord.cellCount();

  const Field fcen = p["centers"];
  if (fcen.present()) {
    fcen.requireSequence();
    if (fcen.node.size() != static_cast<std::size_t>(ncell))
      fcen.fail(std::to_string(fcen.node.size()) + " values", "needs one centre per cell (" + std::to_string(ncell) + ")");
    for (int c = 0; c < ncell; ++c) {
      const Field e = fcen.item(static_cast<std::size_t>(c));
      double v = e.numberIn(-kMaxCoord, kMaxCoord, false, false) + offset;
      const double lo = b[static_cast<std::size_t>(c)];
      const double hi = b[static_cast<std::size_t>(c) + 1];
      if (ps.coord.wrap) v = lo + (v - lo) - kTwoPi * std::floor((v - lo) / kTwoPi);  // 2π-equivalent in [lo, lo+2π)
      if (!(v >= lo && v < hi)) e.fail("must lie in its cell [" + num(lo) + ", " + num(hi) + ")");
      ps.coord.centers.push_back(v);
    }
  } else {
    for (int c = 0; c < ncell; ++c)
      ps.coord.centers.push_back(0.5 * (b[static_cast<std::size_t>(c)] + b[static_cast<std::size_t>(c) + 1]));
  }

  const Field fu = p["use"];
  if (fu.present()) {
    fu.requireSequence();
    if (fu.node.size() == 0) fu.fail("must list at least one cell");
    std::set<int> seen;
    for (std::size_t i = 0; i < fu.node.size(); ++i) {
      const Field e = fu.item(i);
      const int id = static_cast<int>(e.integer(0, ncell - 1));
      if (!seen.insert(id).second) e.fail("duplicate cell id");
      ps.use.push_back(id);
    }
  } else {
    for (int c = 0; c < ncell; ++c) ps.use.push_back(c);
  }

  const Field fe = p["edges"];
  if (!fe.present()) fe.fail("required: {rate_bound: r} or a list of [from, to] pairs");
  if (fe.node.IsMap()) {
    fe.checkKeys({"rate_bound"});
    const Field fr2 = fe["rate_bound"];
    ps.rate = true;
    ps.rate_bound = fr2.numberIn(0.0, kInf, false, false);
    ps.rate_line = fr2.line;
    if (!std::isfinite(ps.rate_bound * sample_time)) fr2.fail("rate_bound * sample_time must be finite");
  } else if (fe.node.IsSequence()) {
    const std::set<int> used(ps.use.begin(), ps.use.end());
    std::set<std::pair<int, int>> seen;
    for (std::size_t i = 0; i < fe.node.size(); ++i) {
      const Field e = fe.item(i);
      e.requireSequence();
      if (e.node.size() != 2) e.fail(std::to_string(e.node.size()) + " values", "an edge is a pair [from, to]");
      const Field f0 = e.item(0);
      const Field f1 = e.item(1);
      const int a = static_cast<int>(f0.integer(0, ncell - 1));
      const int c = static_cast<int>(f1.integer(0, ncell - 1));
      if (!used.count(a)) f0.fail("cell " + std::to_string(a) + " is not a node (see partition.use)");
      if (!used.count(c)) f1.fail("cell " + std::to_string(c) + " is not a node (see partition.use)");
      if (!seen.insert({a, c}).second) e.fail(std::to_string(a) + " -> " + std::to_string(c), "duplicate edge");
      ps.edges.emplace_back(a, c);
    }
  } else {
    fe.fail("must be {rate_bound: r} or a list of [from, to] pairs");
  }
  return ps;
}

}  // namespace

Problem parseProblem(const std::string& text, const std::string& source) {
  core::checkYamlText(text, source);
  const YAML::Node root = [&] {
    try {
      return YAML::Load(text);
    } catch (const YAML::Exception& e) {
      const int line = e.mark.is_null() ? 0 : e.mark.line + 1;
      throw InputError("(document)", "malformed YAML", e.msg, source, line);
    }
  }();
  const Field top{root, "", 1, &source};
  if (!root.IsDefined() || root.IsNull()) top.fail("empty file", "a problem file must be a YAML mapping (see docs/problem-format.md)");
  if (!root.IsMap()) top.fail("must be a YAML mapping of sections (name, model, sample_time, ...)");

  Problem pr;
  try {
    top.checkKeys({"name", "model", "sample_time", "discretization", "partition", "center", "input_center", "bounds",
                   "weights", "design", "sets", "mpc"});
    pr.file = source;
    pr.hash = core::hashHex(text);
    pr.name = top["name"].present() ? top["name"].str() : std::filesystem::path(source).stem().string();

    // model
    const Field fm = top["model"];
    fm.requireMap();
    // A YAML model (`file:` or an inline definition) is read and registered here (model_yaml.cpp).
    const detail::ModelReference mref = detail::readModelReference(fm.node, source, text);
    fm.checkKeys(mref.yaml ? mref.allowed_keys : std::vector<std::string>{"name", "parameters", "file", "equations"});
    const Field fmn = fm["name"];
    const std::string mname = mref.yaml ? mref.name : fmn.str();
    const core::ModelSpec* spec = nullptr;
    try {
      spec = &core::findModel(mname);
    } catch (const InputError& e) {
      throw e.at(source, fmn.line);
    }
    std::map<std::string, double> params;
    const Field fp = fm["parameters"];
    if (fp.present() && !mref.inline_definition) {
      std::vector<std::string> pnames;
      for (const auto& ps : spec->parameters) pnames.push_back(ps.name);
      for (const auto& [k, v] : fp.entries()) {
        const auto it = std::find_if(spec->parameters.begin(), spec->parameters.end(),
                                     [&k = k](const core::ParameterSpec& q) { return q.name == k; });
        if (it == spec->parameters.end()) v.fail("unknown parameter of " + mname + "; known: " + joinNames(pnames));
        params[k] = it->kind == core::ParameterSpec::Kind::kBool ? (v.boolean() ? 1.0 : 0.0) : v.number();
        try {
          (void)core::makeModel(mname, {{k, params[k]}});
        } catch (const InputError& e) {
          throw e.at(source, v.line);
        }
      }
    }
    std::shared_ptr<const core::ContinuousModel> model;
    try {
      model = core::makeModel(mname, params);
    } catch (const InputError& e) {
      throw e.at(source, fm.line);
    }
    pr.model = model;
    const auto snames = model->stateNames();
    const auto inames = model->inputNames();
    const int n = model->stateDim();
    const int m = model->inputDim();

    // sample time and discretisation
    const Field fts = top["sample_time"];
    pr.discretization.sample_time = fts.numberIn(0.0, kInf, true, false);
    const Field fd = top["discretization"];
    if (fd.present()) {
      fd.requireMap();
      fd.checkKeys({"method", "substeps"});
      pr.discretization.method = readChoice<core::DiscretizationMethod>(
          fd["method"], {{"euler", core::DiscretizationMethod::kEuler}, {"rk4", core::DiscretizationMethod::kRk4}},
          core::DiscretizationMethod::kEuler);
      pr.discretization.substeps = fd["substeps"].integer(1, 1, 10000);
    }

    // partition
    const Field fpart = top["partition"];
    PartitionSpec ps = readPartition(fpart, *model, pr.discretization.sample_time);
    const int s = ps.coord.state;

    // centres of the non-scheduling states and inputs
    VectorXd base_center = VectorXd::Zero(n);
    const Field fcenter = top["center"];
    if (fcenter.present())
      forNamed(fcenter, snames, "state", false, [&](int i, const Field& e) {
        if (i == s) e.fail("is the scheduling coordinate; its centre is Theta of each cell");
        base_center[i] = e.number();
      });
    std::optional<VectorXd> input_center;
    const Field fic = top["input_center"];
    if (fic.present()) {
      VectorXd u(m);
      forNamed(fic, inames, "input", true, [&](int i, const Field& e) { u[i] = e.number(); });
      input_center = u;
    }

    // bounds
    const Field fbnd = top["bounds"];
    fbnd.requireMap();
    fbnd.checkKeys({"state_error", "input_error", "disturbance", "input_limits", "jacobian_ranges"});
    Bounds& bd = pr.bounds;
    bd.state_error = readPositiveByName(fbnd["state_error"], snames, "state");
    const Field fil = fbnd["input_limits"];
    {
      VectorXd lo(m), hi(m);
      forNamed(fil, inames, "input", true, [&](int i, const Field& e) {
        const auto [a, b] = e.interval(true);
        lo[i] = a;
        hi[i] = b;
      });
      bd.input_limits = core::Box(lo, hi);
    }
    const Field fie = fbnd["input_error"];
    if (fie.present()) {
      bd.input_error = 0.5 * bd.input_limits.width();
      forNamed(fie, inames, "input", false, [&](int i, const Field& e) { bd.input_error[i] = e.numberIn(0.0, kInf, true, false); });
    } else {
      bd.input_error = 0.5 * bd.input_limits.width();
    }
    {
      VectorXd lo = VectorXd::Zero(n), hi = VectorXd::Zero(n);
      const Field fdist = fbnd["disturbance"];
      if (fdist.present())
        forNamed(fdist, snames, "state", false, [&](int i, const Field& e) {
          if (e.present() && e.node.IsSequence()) {
            const auto [a, b] = e.interval(false);
            if (!(a <= 0.0 && b >= 0.0)) e.fail("[" + num(a) + ", " + num(b) + "]", "must contain 0");
            lo[i] = a;
            hi[i] = b;
          } else {
            const double v = e.numberIn(0.0, kInf, false, false);
            lo[i] = -v;
            hi[i] = v;
          }
        });
      bd.disturbance = core::Box(lo, hi);
    }
    {
      VectorXd lo = VectorXd::Constant(n, -kInf), hi = VectorXd::Constant(n, kInf);
      const Field fjr = fbnd["jacobian_ranges"];
      if (fjr.present())
        forNamed(fjr, snames, "state", false, [&](int i, const Field& e) {
          if (i == s) e.fail("(range)", "is the scheduling coordinate; its range is the cell plus state_error");
          const auto [a, b] = e.interval(false);
          if (!(a <= base_center[i] && base_center[i] <= b))
            e.fail("[" + num(a) + ", " + num(b) + "]", "must contain the centre value " + num(base_center[i]));
          lo[i] = a;
          hi[i] = b;
        });
      bd.jacobian_ranges = core::Box(lo, hi);
    }

    // weights
    const Field fw = top["weights"];
    fw.requireMap();
    fw.checkKeys({"L", "R", "nodes"});
    const MatrixXd L = readWeight(fw["L"], n);
    const MatrixXd R = readWeight(fw["R"], m);
    std::map<int, std::pair<MatrixXd, MatrixXd>> node_weights;
    const Field fwn = fw["nodes"];
    if (fwn.present()) {
      for (const auto& [k, v] : fwn.entries()) {
        Field key = v;
        const int id = static_cast<int>(Field{YAML::Node(k), v.path, v.line, v.file}.integer(0, ps.coord.cellCount() - 1));
        if (std::find(ps.use.begin(), ps.use.end(), id) == ps.use.end())
          key.fail(k, "is not a node of the graph (see partition.use)");
        v.requireMap();
        v.checkKeys({"L", "R"});
        node_weights[id] = {v["L"].present() ? readWeight(v["L"], n) : L, v["R"].present() ? readWeight(v["R"], m) : R};
      }
    }

    // nodes
    std::vector<Node> nodes;
    const auto& b = ps.coord.boundaries;
    for (int c : ps.use) {
      Node nd;
      nd.id = c;
      nd.cell_index = {c};
      double lo = b[static_cast<std::size_t>(c)];
      double hi = b[static_cast<std::size_t>(c) + 1];
      double th = ps.coord.centers[static_cast<std::size_t>(c)];
      if (ps.coord.wrap) {  // representative with Θ in (−π, π]
        const double shift = core::wrapAngle(th) - th;
        lo += shift;
        hi += shift;
        th += shift;
      }
      nd.cell = core::Box(VectorXd::Constant(1, lo), VectorXd::Constant(1, hi));
      nd.theta = VectorXd::Constant(1, th);
      nd.x_center = base_center;
      nd.x_center[s] = th;
      if (input_center) {
        nd.u_center = *input_center;
      } else {
        auto u = model->steadyStateInput(nd.x_center);
        if (!u) {
          VectorXd hover = nd.x_center;
          hover[s] = 0.0;  // the hover-like centre: scheduling coordinate at 0
          u = model->steadyStateInput(hover);
        }
        if (!u || u->size() != m)
          fic.fail("model " + mname + " has no steady-state input at the centre of node " + std::to_string(c) +
                   "; give input_center");
        nd.u_center = *u;
      }
      if (!bd.input_limits.contains(nd.u_center, 1e-12))
        fil.fail("(limits)", "the input centre of node " + std::to_string(c) + " lies outside input_limits");
      VectorXd rlo(n), rhi(n);
      for (int i = 0; i < n; ++i) {
        const double e = bd.state_error[i];
        if (i == s) {
          rlo[i] = lo - e;
          rhi[i] = hi + e;
        } else if (std::isfinite(bd.jacobian_ranges.lower[i])) {
          rlo[i] = bd.jacobian_ranges.lower[i];
          rhi[i] = bd.jacobian_ranges.upper[i];
        } else {
          rlo[i] = nd.x_center[i] - e;
          rhi[i] = nd.x_center[i] + e;
        }
      }
      nd.region = core::Box(rlo, rhi);
      nd.input_region = bd.input_limits;
      const auto w = node_weights.find(c);
      nd.L = w == node_weights.end() ? L : w->second.first;
      nd.R = w == node_weights.end() ? R : w->second.second;
      nodes.push_back(std::move(nd));
    }
    std::vector<CoordinatePartition> coords{ps.coord};
    std::vector<std::pair<int, int>> edges = ps.edges;
    if (ps.rate) {
      try {
        edges = PartitionGraph::edgesFromRateBound(coords, nodes, {ps.rate_bound}, pr.discretization.sample_time);
      } catch (const InputError& e) {
        throw e.at(source, ps.rate_line);
      }
    }
    try {
      pr.graph = PartitionGraph(coords, std::move(nodes), edges);
    } catch (const InputError& e) {
      throw e.within("partition").at(source, fpart.line);
    }

    // design options
    const Field fdes = top["design"];
    if (fdes.present()) {
      fdes.requireMap();
      fdes.checkKeys({"epsilon", "gamma", "common_q", "objective", "enclosure", "polygon_piece_deg", "scaling",
                      "state_scale", "input_scale", "sample_check", "diagnose", "vertex_warning", "max_iterations",
                      "time_limit", "tube_aware", "tube_weight", "tube_contractions", "plant_correction"});
      DesignOptions& d = pr.design;
      if (fdes["epsilon"].present()) d.epsilon = fdes["epsilon"].numberIn(0.0, 1.0, true, false);
      if (fdes["gamma"].present()) d.gamma = fdes["gamma"].numberIn(0.0, 1.0, true, false);
      d.common_q = fdes["common_q"].boolean(d.common_q);
      d.objective = readChoice<DesignObjective>(
          fdes["objective"], {{"trace", DesignObjective::kTrace}, {"min_eigenvalue", DesignObjective::kMinEigenvalue}},
          d.objective);
      d.enclosure = readChoice<EnclosureMethod>(fdes["enclosure"],
                                                {{"auto", EnclosureMethod::kAuto},
                                                 {"parametric", EnclosureMethod::kParametric},
                                                 {"interval", EnclosureMethod::kInterval}},
                                                d.enclosure);
      if (fdes["polygon_piece_deg"].present())
        d.polygon_piece_deg = fdes["polygon_piece_deg"].numberIn(0.0, 90.0, true, false);
      d.scaling = fdes["scaling"].boolean(d.scaling);
      if (fdes["state_scale"].present()) d.state_scale = readPositiveByName(fdes["state_scale"], snames, "state");
      if (fdes["input_scale"].present()) d.input_scale = readPositiveByName(fdes["input_scale"], inames, "input");
      d.sample_check = fdes["sample_check"].integer(d.sample_check, 0, 100000000);
      d.diagnose = fdes["diagnose"].boolean(d.diagnose);
      d.vertex_warning = fdes["vertex_warning"].integer(d.vertex_warning, 1, 1 << 30);
      d.max_iterations = fdes["max_iterations"].integer(d.max_iterations, 1, 100000);
      if (fdes["time_limit"].present()) d.time_limit = fdes["time_limit"].numberIn(0.0, 1e7, false, false);
      d.tube_aware = fdes["tube_aware"].boolean(d.tube_aware);
      d.plant_correction = fdes["plant_correction"].boolean(d.plant_correction);
      if (fdes["tube_weight"].present()) d.tube_weight = fdes["tube_weight"].numberIn(0.0, 1e12, false, false);
      const Field fc = fdes["tube_contractions"];
      if (fc.present()) {
        fc.requireSequence();
        d.tube_contractions.clear();
        for (std::size_t i = 0; i < fc.node.size(); ++i) d.tube_contractions.push_back(fc.item(i).numberIn(0.0, 1.0, true, true));
        if (d.tube_contractions.empty()) fc.fail("(empty)", "give at least one contraction in (0, 1)");
      }
    }

    // set options
    const Field fsets = top["sets"];
    if (fsets.present()) {
      fsets.requireMap();
      fsets.checkKeys({"compute", "max_iterations", "terminal_row_cap", "terminal_all_vertices", "terminal_per_node",
                       "disturbance_samples", "discretization_error", "w_bound", "w_sub_boxes", "extra_directions", "template_powers", "time_limit",
                       "tube", "terminal", "rci_iterations"});
      SetOptions& so = pr.sets;
      so.compute = fsets["compute"].boolean(so.compute);
      so.max_iterations = fsets["max_iterations"].integer(so.max_iterations, 1, 1000000);
      so.terminal_row_cap = fsets["terminal_row_cap"].integer(so.terminal_row_cap, 1, 1000000);
      so.terminal_all_vertices = fsets["terminal_all_vertices"].boolean(so.terminal_all_vertices);
      so.terminal_per_node = fsets["terminal_per_node"].boolean(so.terminal_per_node);
      so.disturbance_samples = fsets["disturbance_samples"].integer(so.disturbance_samples, 0, 100000000);
      if (fsets["discretization_error"].present()) {
        so.discretization_error = fsets["discretization_error"].str();
        if (so.discretization_error != "proved" && so.discretization_error != "sampled")
          fsets["discretization_error"].fail(so.discretization_error, "must be proved or sampled");
      }
      if (fsets["w_bound"].present()) {
        so.w_bound = fsets["w_bound"].str();
        if (so.w_bound != "auto" && so.w_bound != "mean_value" && so.w_bound != "second_order")
          fsets["w_bound"].fail(so.w_bound, "must be auto, mean_value or second_order");
      }
      so.w_sub_boxes = fsets["w_sub_boxes"].integer(so.w_sub_boxes, 1, 10000000);
      so.template_powers = fsets["template_powers"].integer(so.template_powers, 0, 20);
      so.rci_iterations = fsets["rci_iterations"].integer(so.rci_iterations, 0, 1000000);
      if (fsets["terminal"].present()) {
        so.terminal = fsets["terminal"].str();
        if (so.terminal != "maximal" && so.terminal != "scaled_tube")
          fsets["terminal"].fail(so.terminal, "must be maximal or scaled_tube");
      }
      if (fsets["tube"].present()) {
        so.tube = fsets["tube"].str();
        if (so.tube != "common" && so.tube != "per_node") fsets["tube"].fail(so.tube, "must be common or per_node");
      }
      if (fsets["time_limit"].present()) so.time_limit = fsets["time_limit"].numberIn(0.0, 1e7, false, false);
      const Field fx = fsets["extra_directions"];
      if (fx.present()) {
        fx.requireSequence();
        for (std::size_t i = 0; i < fx.node.size(); ++i) {
          const Field e = fx.item(i);
          e.requireSequence();
          if (e.node.size() != static_cast<std::size_t>(n))
            e.fail(std::to_string(e.node.size()) + " values", "a direction has " + std::to_string(n) + " entries");
          VectorXd d(n);
          for (int j = 0; j < n; ++j) d[j] = e.item(static_cast<std::size_t>(j)).number();
          if (d.norm() == 0.0) e.fail("(zero)", "a direction must be nonzero");
          so.extra_directions.push_back(d);
        }
      }
    }

    // MPC settings
    const Field fmpc = top["mpc"];
    if (fmpc.present()) {
      fmpc.requireMap();
      fmpc.checkKeys({"horizon", "terminal", "tube_start", "soft_l1", "soft_l2", "max_iterations", "tolerance"});
      core::MpcSettings& ms = pr.mpc;
      ms.horizon = fmpc["horizon"].integer(ms.horizon, 1, 1000);
      ms.terminal = readChoice<core::TerminalMode>(
          fmpc["terminal"],
          {{"set", core::TerminalMode::kSet}, {"soft", core::TerminalMode::kSoft}, {"none", core::TerminalMode::kNone}},
          ms.terminal);
      ms.tube_start = readChoice<core::TubeStart>(
          fmpc["tube_start"], {{"polytope", core::TubeStart::kPolytope}, {"fixed", core::TubeStart::kFixed}},
          ms.tube_start);
      if (fmpc["soft_l1"].present()) ms.soft_l1 = fmpc["soft_l1"].numberIn(0.0, kInf, false, false);
      if (fmpc["soft_l2"].present()) ms.soft_l2 = fmpc["soft_l2"].numberIn(0.0, kInf, false, false);
      ms.max_iterations = fmpc["max_iterations"].integer(ms.max_iterations, 1, 100000);
      if (fmpc["tolerance"].present()) ms.tolerance = fmpc["tolerance"].numberIn(0.0, 1.0, true, false);
    }
  } catch (const YAML::Exception& e) {  // defensive: conversions are all checked above
    const int line = e.mark.is_null() ? 0 : e.mark.line + 1;
    throw InputError("(document)", "invalid YAML", e.msg, source, line);
  }
  return pr;
}

Problem loadProblem(const std::string& path) {
  return parseProblem(core::readInputFile(path, "problem file"), path);
}

}  // namespace tubewalk::graph
