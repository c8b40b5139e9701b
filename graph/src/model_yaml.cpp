// YAML models (docs/model-format.md). yaml-cpp stays in this file and problem.cpp.
#include "model_yaml.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "tubewalk/core/error.hpp"
#include "tubewalk/graph/model_file.hpp"

namespace tubewalk::graph {
namespace detail {
namespace {

int lineOf(const YAML::Node& n, int fallback) {
  if (!n.IsDefined()) return fallback;
  const YAML::Mark m = n.Mark();
  return m.is_null() || m.line < 0 ? fallback : m.line + 1;
}

std::string textOf(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "(missing)";
  if (n.IsScalar()) return n.Scalar();
  if (n.IsMap()) return "(mapping)";
  return "(sequence)";
}

class Reader {
 public:
  Reader(const std::string& source, const std::string& text) : source_(source) {
    std::istringstream in(text);
    std::string l;
    while (std::getline(in, l)) lines_.push_back(l);
  }

  [[noreturn]] void fail(const YAML::Node& n, int fallback_line, const std::string& field, const std::string& value,
                         const std::string& rule) const {
    throw InputError(field, value, rule, source_, lineOf(n, fallback_line));
  }

  void checkKeys(const YAML::Node& map, int line, const std::string& field, const std::vector<std::string>& allowed) const {
    for (auto it = map.begin(); it != map.end(); ++it) {
      const std::string k = it->first.IsScalar() ? it->first.Scalar() : "(non-scalar key)";
      if (std::find(allowed.begin(), allowed.end(), k) == allowed.end()) {
        std::string a;
        for (const auto& s : allowed) a += (a.empty() ? "" : ", ") + s;
        fail(it->first, line, field + "." + k, textOf(it->second), "unknown key; allowed keys of " + field + ": " + a);
      }
    }
  }

  std::string scalar(const YAML::Node& n, int line, const std::string& field) const {
    if (!n.IsDefined() || n.IsNull()) fail(n, line, field, "(missing)", "required value is missing");
    if (!n.IsScalar()) fail(n, line, field, textOf(n), "must be a single value");
    return n.Scalar();
  }

  double number(const YAML::Node& n, int line, const std::string& field) const {
    const std::string s = scalar(n, line, field);
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v)) fail(n, line, field, s, "must be a finite number");
    return v;
  }

  bool boolean(const YAML::Node& n, int line, const std::string& field) const {
    const std::string s = scalar(n, line, field);
    if (s == "true" || s == "True" || s == "TRUE") return true;
    if (s == "false" || s == "False" || s == "FALSE") return false;
    fail(n, line, field, s, "must be true or false");
  }

  /// An expression scalar with its file position (1-based column of its first character when the
  /// scalar is on one line, plain or quoted).
  core::SourceText expression(const YAML::Node& n, int line, const std::string& field) const {
    core::SourceText t;
    t.text = scalar(n, line, field);
    t.file = source_;
    t.field = field;
    t.line = lineOf(n, line);
    const YAML::Mark m = n.Mark();
    if (!m.is_null() && m.line >= 0 && static_cast<std::size_t>(m.line) < lines_.size() &&
        t.text.find('\n') == std::string::npos) {
      const std::string& l = lines_[static_cast<std::size_t>(m.line)];
      const auto c = static_cast<std::size_t>(m.column);
      if (c < l.size()) {
        if (l[c] == '"' || l[c] == '\'') t.column = static_cast<int>(c) + 2;
        else if (l[c] != '|' && l[c] != '>') t.column = static_cast<int>(c) + 1;
      }
    }
    return t;
  }

  std::vector<core::VariableInfo> variables(const YAML::Node& n, int line, const std::string& field, bool required) const {
    std::vector<core::VariableInfo> v;
    if (!n.IsDefined() || n.IsNull()) {
      if (required) fail(n, line, field, "(missing)", "required list is missing");
      return v;
    }
    if (!n.IsSequence()) fail(n, line, field, textOf(n), "must be a list of names or {name, unit, angle} mappings");
    for (std::size_t i = 0; i < n.size(); ++i) {
      const YAML::Node e = n[i];
      const std::string f = field + "[" + std::to_string(i) + "]";
      const int l = lineOf(e, line);
      core::VariableInfo vi;
      if (e.IsScalar()) {
        vi.name = e.Scalar();
      } else if (e.IsMap()) {
        checkKeys(e, l, f, {"name", "unit", "angle"});
        vi.name = scalar(e["name"], l, f + ".name");
        if (e["unit"].IsDefined() && !e["unit"].IsNull()) vi.unit = scalar(e["unit"], l, f + ".unit");
        if (e["angle"].IsDefined()) vi.angle = boolean(e["angle"], l, f + ".angle");
      } else {
        fail(e, l, f, textOf(e), "must be a name or a {name, unit, angle} mapping");
      }
      v.push_back(vi);
    }
    return v;
  }

  const std::string& source() const { return source_; }

 private:
  std::string source_;
  std::vector<std::string> lines_;
};

/// Entries of `map` indexed by the names in `names`; every name once, no other key.
std::vector<YAML::Node> byName(const Reader& r, const YAML::Node& map, int line, const std::string& field,
                               const std::vector<core::VariableInfo>& names, const char* what) {
  if (!map.IsMap()) r.fail(map, line, field, textOf(map), std::string("must be a mapping from ") + what + " names to expressions");
  std::vector<YAML::Node> out(names.size());
  std::vector<bool> seen(names.size(), false);
  for (auto it = map.begin(); it != map.end(); ++it) {
    const std::string k = it->first.IsScalar() ? it->first.Scalar() : "";
    const auto pos = std::find_if(names.begin(), names.end(), [&](const core::VariableInfo& v) { return v.name == k; });
    if (pos == names.end()) {
      std::string known;
      for (const auto& v : names) known += (known.empty() ? "" : ", ") + v.name;
      r.fail(it->first, line, field + "." + k, textOf(it->second), std::string("unknown ") + what + "; the " + what + "s are: " + known);
    }
    const auto i = static_cast<std::size_t>(pos - names.begin());
    if (seen[i]) r.fail(it->first, line, field + "." + k, textOf(it->second), "duplicate key");
    seen[i] = true;
    out[i] = it->second;
  }
  for (std::size_t i = 0; i < names.size(); ++i)
    if (!seen[i]) r.fail(map, line, field, "(mapping)", std::string("no equation for ") + what + " " + names[i].name);
  return out;
}

core::ModelDefinition readDefinition(const Reader& r, const YAML::Node& node, int line) {
  const std::string f = "model";
  if (!node.IsMap()) r.fail(node, line, f, textOf(node), "must be a mapping (see docs/model-format.md)");
  const int l = lineOf(node, line);
  r.checkKeys(node, l, f, {"name", "description", "states", "inputs", "parameters", "equations", "steady_state"});
  core::ModelDefinition d;
  d.file = r.source();
  d.line = l;
  d.name = r.scalar(node["name"], l, "model.name");
  if (node["description"].IsDefined()) d.description = r.scalar(node["description"], l, "model.description");
  d.states = r.variables(node["states"], l, "model.states", true);
  d.inputs = r.variables(node["inputs"], l, "model.inputs", false);
  const YAML::Node ps = node["parameters"];
  if (ps.IsDefined() && !ps.IsNull()) {
    if (!ps.IsMap()) r.fail(ps, l, "model.parameters", textOf(ps), "must be a mapping name: value or name: {value, unit}");
    for (auto it = ps.begin(); it != ps.end(); ++it) {
      core::ModelParameterDef p;
      p.name = r.scalar(it->first, l, "model.parameters");
      const std::string pf = "model.parameters." + p.name;
      const int pl = lineOf(it->first, l);
      if (it->second.IsMap()) {
        r.checkKeys(it->second, pl, pf, {"value", "unit", "description"});
        p.value = r.number(it->second["value"], pl, pf + ".value");
        if (it->second["unit"].IsDefined()) p.unit = r.scalar(it->second["unit"], pl, pf + ".unit");
        if (it->second["description"].IsDefined()) p.description = r.scalar(it->second["description"], pl, pf + ".description");
      } else {
        p.value = r.number(it->second, pl, pf);
      }
      d.parameters.push_back(p);
    }
  }
  const YAML::Node eq = node["equations"];
  if (!eq.IsDefined() || eq.IsNull()) r.fail(eq, l, "model.equations", "(missing)", "one equation per state is required");
  const auto eqs = byName(r, eq, lineOf(eq, l), "model.equations", d.states, "state");
  for (std::size_t i = 0; i < eqs.size(); ++i)
    d.equations.push_back(r.expression(eqs[i], lineOf(eq, l), "model.equations." + d.states[i].name));
  const YAML::Node ss = node["steady_state"];
  if (ss.IsDefined() && !ss.IsNull()) {
    const auto v = byName(r, ss, lineOf(ss, l), "model.steady_state", d.inputs, "input");
    for (std::size_t i = 0; i < v.size(); ++i)
      d.steady_state.push_back(r.expression(v[i], lineOf(ss, l), "model.steady_state." + d.inputs[i].name));
  }
  // Parse now so that every expression error carries this file's positions.
  (void)core::ExpressionModel(d);
  return d;
}

std::string readText(const std::string& path, const std::string& field, const std::string& from, int line) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(field, path, "cannot open the model file", from, line);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

YAML::Node loadYaml(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError("", "malformed YAML", e.msg, source, e.mark.is_null() ? 0 : e.mark.line + 1);
  }
}

}  // namespace

core::ModelDefinition readModelDefinition(const YAML::Node& node, const std::string& source, const std::string& text) {
  const Reader r(source, text);
  return readDefinition(r, node, 1);
}

ModelReference readModelReference(const YAML::Node& model, const std::string& source, const std::string& text) {
  ModelReference ref;
  if (!model.IsMap()) return ref;
  const bool has_file = model["file"].IsDefined();
  const bool has_eq = model["equations"].IsDefined();
  if (!has_file && !has_eq) return ref;  // a registered model by name
  const Reader r(source, text);
  const int l = lineOf(model, 1);
  if (has_file && has_eq)
    r.fail(model["file"], l, "model.file", textOf(model["file"]), "give either file or an inline definition (equations), not both");
  ref.yaml = true;
  if (has_eq) {
    ref.inline_definition = true;
    ref.allowed_keys = {"name", "description", "states", "inputs", "parameters", "equations", "steady_state"};
    core::ModelDefinition d = readDefinition(r, model, l);
    core::registerModelDefinition(d);
    ref.name = d.name;
    return ref;
  }
  ref.allowed_keys = {"file", "parameters"};
  const std::string rel = r.scalar(model["file"], l, "model.file");
  std::filesystem::path p(rel);
  if (p.is_relative()) p = std::filesystem::path(source).parent_path() / p;
  const std::string path = p.lexically_normal().string();
  const std::string ftext = readText(path, "model.file", source, lineOf(model["file"], l));
  core::ModelDefinition d = parseModelText(ftext, path);
  core::registerModelDefinition(d);
  ref.name = d.name;
  return ref;
}

}  // namespace detail

core::ModelDefinition parseModelText(const std::string& text, const std::string& source) {
  const YAML::Node root = detail::loadYaml(text, source);
  if (!root.IsMap() || !root["model"].IsDefined())
    throw InputError("model", "(missing)", "a model file is a mapping with one key, model (see docs/model-format.md)", source, 1);
  for (auto it = root.begin(); it != root.end(); ++it)
    if (!it->first.IsScalar() || it->first.Scalar() != "model")
      throw InputError(it->first.IsScalar() ? it->first.Scalar() : "(key)", "(value)",
                       "unknown key; a model file has only the key model", source, detail::lineOf(it->first, 1));
  return detail::readModelDefinition(root["model"], source, text);
}

core::ModelDefinition loadModelFile(const std::string& path) {
  return parseModelText(detail::readText(path, "model file", "", 0), path);
}

std::string registerModelFile(const std::string& path) {
  const core::ModelDefinition d = loadModelFile(path);
  core::registerModelDefinition(d);
  return d.name;
}

}  // namespace tubewalk::graph
