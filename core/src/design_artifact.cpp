#include "tubewalk/core/design_artifact.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <unordered_map>

#include "tubewalk/core/error.hpp"
#include "tubewalk/core/expression_model.hpp"
#include "tubewalk/core/input_file.hpp"

namespace tubewalk::core {
namespace {

using nlohmann::json;

json mat(const MatrixXd& M) {
  json rows = json::array();
  for (Index r = 0; r < M.rows(); ++r) {
    json row = json::array();
    for (Index c = 0; c < M.cols(); ++c) row.push_back(M(r, c));
    rows.push_back(row);
  }
  return rows;
}

json vec(const VectorXd& v) {
  json a = json::array();
  for (Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

json box(const Box& b) { return json{{"lower", vec(b.lower)}, {"upper", vec(b.upper)}}; }

json poly(const HPolytope& p) { return json{{"rows", p.rows()}, {"H", mat(p.H)}, {"h", vec(p.h)}}; }

/// Largest magnitude of a number in a design artifact. Physical values, gains and set
/// coefficients of any sane design are many orders below; beyond it LP and QP solvers lose all
/// precision (GLPK aborts on 1e308 coefficients), so such a file is refused (decision 75).
constexpr double kMaxMagnitude = 1e12;

std::string fmtNum(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

/// Short text of a JSON value for a message: scalars as written, containers by kind and size
/// (never the whole value; the nesting of a hostile file may be deep).
std::string brief(const json& v) {
  switch (v.type()) {
    case json::value_t::object: return "(object of " + std::to_string(v.size()) + " keys)";
    case json::value_t::array: return "(list of " + std::to_string(v.size()) + ")";
    case json::value_t::string: return "\"" + v.get_ref<const std::string&>() + "\"";
    case json::value_t::null: return "null";
    case json::value_t::boolean: return v.get<bool>() ? "true" : "false";
    case json::value_t::number_integer: return std::to_string(v.get<std::int64_t>());
    case json::value_t::number_unsigned: return std::to_string(v.get<std::uint64_t>());
    case json::value_t::number_float: {
      const double d = v.get<double>();
      return std::isfinite(d) ? fmtNum(d) : std::string("(beyond double range)");
    }
    default: return "(value)";
  }
}

/// Line of every key and list element, recorded while parsing (nlohmann 3.11 keeps no positions):
/// the parser reads through an iterator that remembers the last byte it handed out.
struct LineMap {
  std::vector<std::size_t> newlines;  // byte offsets of '\n'
  std::unordered_map<std::string, int> line_of;  // internal path → 1-based line

  [[nodiscard]] int lineAt(std::size_t offset) const {
    return 1 + static_cast<int>(std::lower_bound(newlines.begin(), newlines.end(), offset) - newlines.begin());
  }
  [[nodiscard]] int find(const std::string& path) const {
    auto it = line_of.find(path);
    return it == line_of.end() ? 0 : it->second;
  }
};

struct TrackingIterator {
  using iterator_category = std::forward_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = const char&;
  const char* p = nullptr;
  const char** last = nullptr;
  reference operator*() const {
    *last = p;
    return *p;
  }
  TrackingIterator& operator++() {
    ++p;
    return *this;
  }
  TrackingIterator operator++(int) {
    TrackingIterator t = *this;
    ++p;
    return t;
  }
  bool operator==(const TrackingIterator& o) const { return p == o.p; }
  bool operator!=(const TrackingIterator& o) const { return p != o.p; }
};

constexpr char kSep = '\x1f';  // separator of internal paths (never in a message)

/// Parses `text` into `j`, filling `lines`; refuses nesting deeper than kMaxInputDepth.
void parseWithLines(const std::string& text, const std::string& source, json& j, LineMap& lines) {
  for (std::size_t i = 0; i < text.size(); ++i)
    if (text[i] == '\n') lines.newlines.push_back(i);
  const char* begin = text.data();
  const char* last = begin;
  struct Frame {
    bool array;
    std::size_t next = 0;
    std::string key;
    std::string path;    // internal (kSep-separated)
    std::string dotted;  // as in messages: nodes[0].K
  };
  std::vector<Frame> stack;
  // Line of the last token: the lexer reads one byte past a number, so step back over blanks.
  auto tokenLine = [&] {
    std::size_t off = static_cast<std::size_t>(last - begin);
    if (off >= text.size()) off = text.empty() ? 0 : text.size() - 1;
    while (off > 0 && (text[off] == ' ' || text[off] == '\n' || text[off] == '\r' || text[off] == '\t' ||
                       text[off] == ',' || text[off] == ']' || text[off] == '}'))
      --off;
    return lines.lineAt(off);
  };
  auto dottedKey = [](const std::string& base, const std::string& key) {
    return base.empty() ? key : base + "." + key;
  };
  auto valuePath = [&]() -> std::pair<std::string, std::string> {
    if (stack.empty()) return {};
    Frame& f = stack.back();
    if (f.array) {
      const std::string idx = std::to_string(f.next++);
      std::string p = f.path + kSep + idx;
      lines.line_of.emplace(p, tokenLine());
      return {std::move(p), f.dotted + "[" + idx + "]"};
    }
    return {f.path + kSep + f.key, dottedKey(f.dotted, f.key)};
  };
  json::parser_callback_t cb = [&](int /*depth*/, json::parse_event_t ev, json& parsed) -> bool {
    switch (ev) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start: {
        auto [p, dp] = valuePath();
        if (stack.size() >= static_cast<std::size_t>(kMaxInputDepth))
          throw InputError(dp.empty() ? std::string("(document)") : dp,
                           "nesting deeper than " + std::to_string(kMaxInputDepth),
                           "a design artifact nests at most " + std::to_string(kMaxInputDepth) + " levels",
                           source, tokenLine());
        stack.push_back({ev == json::parse_event_t::array_start, 0, {}, std::move(p), std::move(dp)});
        break;
      }
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        if (!stack.empty()) stack.pop_back();
        break;
      case json::parse_event_t::key:
        if (!stack.empty()) {
          stack.back().key = parsed.get<std::string>();
          lines.line_of.emplace(stack.back().path + kSep + stack.back().key, tokenLine());
        }
        break;
      case json::parse_event_t::value:
        valuePath();
        break;
    }
    return true;
  };
  // Where a syntax error happened, as a field path ("(document)" at the top level).
  auto here = [&]() -> std::string {
    if (stack.empty()) return "(document)";
    const Frame& f = stack.back();
    if (f.array) return f.dotted + "[" + std::to_string(f.next) + "]";
    return f.key.empty() ? (f.dotted.empty() ? std::string("(document)") : f.dotted) : dottedKey(f.dotted, f.key);
  };
  TrackingIterator first{begin, &last}, end{begin + text.size(), &last};
  try {
    j = json::parse(first, end, cb);
  } catch (const json::parse_error& e) {
    // e.byte is 1-based and counts bytes read, so it is the offending byte.
    const std::size_t off = e.byte > 0 ? std::min<std::size_t>(e.byte - 1, text.size()) : 0;
    std::string what = e.what();
    const auto pos = what.find(": syntax error ");
    if (pos != std::string::npos) what = what.substr(pos + 2);
    throw InputError(here(), "malformed JSON", what, source, lines.lineAt(off));
  } catch (const json::exception& e) {  // out_of_range 406: number beyond double range
    std::string what = e.what();
    const auto pos = what.find("] ");
    if (pos != std::string::npos) what = what.substr(pos + 2);
    throw InputError(here(), "malformed JSON", what + " (numbers must be within +-1.8e308)", source, tokenLine());
  }
}

/// Reader with the path of the current key, for error messages.
class Reader {
 public:
  Reader(const json& j, std::string path, std::string ipath, const std::string& source, const LineMap& lines,
         int line)
      : j_(j), path_(std::move(path)), ipath_(std::move(ipath)), src_(source), lines_(lines), line_(line) {}

  [[nodiscard]] bool has(const char* k) const { return j_.is_object() && j_.contains(k) && !j_.at(k).is_null(); }
  [[nodiscard]] Reader at(const char* k) const {
    if (!has(k)) fail(k, "(missing)", j_.is_object() && j_.contains(k) ? "must not be null" : "missing key");
    const std::string ip = ipath_ + kSep + k;
    const int l = lines_.find(ip);
    return Reader(j_.at(k), join(k), ip, src_, lines_, l > 0 ? l : line_);
  }
  [[nodiscard]] Reader at(std::size_t i) const {
    const std::string ip = ipath_ + kSep + std::to_string(i);
    const int l = lines_.find(ip);
    return Reader(j_.at(i), path_ + "[" + std::to_string(i) + "]", ip, src_, lines_, l > 0 ? l : line_);
  }
  [[nodiscard]] std::size_t size() const { return j_.is_array() ? j_.size() : 0; }
  [[nodiscard]] const json& raw() const { return j_; }
  [[nodiscard]] int line() const { return line_; }

  // ---- typed values of this node -------------------------------------------------------------
  [[nodiscard]] double number(double lo = -kMaxMagnitude, double hi = kMaxMagnitude) const {
    if (!j_.is_number()) failHere("must be a number");
    const double v = j_.get<double>();
    if (!std::isfinite(v)) failHere("must be a finite number (within double range)");
    if (v < lo || v > hi) failHere("must be in [" + fmtNum(lo) + ", " + fmtNum(hi) + "]");
    return v;
  }
  [[nodiscard]] long long integer(long long lo, long long hi) const {
    long long v = 0;
    if (j_.is_number_unsigned()) {
      const auto u = j_.get<std::uint64_t>();
      if (u > static_cast<std::uint64_t>(hi)) failHere(rangeRule(lo, hi));
      v = static_cast<long long>(u);
    } else if (j_.is_number_integer()) {
      v = j_.get<std::int64_t>();
    } else {
      failHere("must be an integer");
    }
    if (v < lo || v > hi) failHere(rangeRule(lo, hi));
    return v;
  }
  [[nodiscard]] std::string string() const {
    if (!j_.is_string()) failHere("must be a string");
    return j_.get<std::string>();
  }
  [[nodiscard]] bool boolean() const {
    if (!j_.is_boolean()) failHere("must be true or false");
    return j_.get<bool>();
  }
  void requireArray(std::size_t max = kMaxList) const {
    if (!j_.is_array()) failHere("must be a list");
    if (j_.size() > max) failHere("at most " + std::to_string(max) + " entries");
  }
  void requireObject() const {
    if (!j_.is_object()) failHere("must be an object");
  }

  // ---- typed values of key k ----------------------------------------------------------------
  [[nodiscard]] double num(const char* k, double lo = -kMaxMagnitude, double hi = kMaxMagnitude) const {
    return at(k).number(lo, hi);
  }
  [[nodiscard]] double numOr(const char* k, double def, double lo = -kMaxMagnitude, double hi = kMaxMagnitude) const {
    return has(k) ? num(k, lo, hi) : def;
  }
  [[nodiscard]] int integer(const char* k, long long lo, long long hi) const {
    return static_cast<int>(at(k).integer(lo, hi));
  }
  [[nodiscard]] int intOr(const char* k, int def, long long lo, long long hi) const {
    return has(k) ? integer(k, lo, hi) : def;
  }
  [[nodiscard]] std::string str(const char* k) const { return at(k).string(); }
  [[nodiscard]] std::string strOr(const char* k, const std::string& def) const { return has(k) ? str(k) : def; }
  [[nodiscard]] bool flag(const char* k) const { return at(k).boolean(); }
  [[nodiscard]] bool flagOr(const char* k, bool def) const { return has(k) ? flag(k) : def; }

  [[nodiscard]] std::vector<std::string> strings(const char* k) const {
    Reader r = at(k);
    r.requireArray();
    std::vector<std::string> out;
    for (std::size_t i = 0; i < r.size(); ++i) out.push_back(r.at(i).string());
    return out;
  }
  [[nodiscard]] std::vector<bool> flags(const char* k) const {
    Reader r = at(k);
    r.requireArray();
    std::vector<bool> out;
    for (std::size_t i = 0; i < r.size(); ++i) out.push_back(r.at(i).boolean());
    return out;
  }
  [[nodiscard]] std::vector<int> ints(const char* k, long long lo, long long hi) const {
    Reader r = at(k);
    r.requireArray();
    std::vector<int> out;
    for (std::size_t i = 0; i < r.size(); ++i) out.push_back(static_cast<int>(r.at(i).integer(lo, hi)));
    return out;
  }
  [[nodiscard]] VectorXd vector(const char* k, Index want = -1) const {
    Reader r = at(k);
    if (!r.j_.is_array()) r.failHere("must be a list of numbers");
    if (r.j_.size() > kMaxList) r.failHere("at most " + std::to_string(kMaxList) + " entries");
    if (want >= 0 && r.j_.size() != static_cast<std::size_t>(want))
      r.failHere("must have " + std::to_string(want) + " entries");
    VectorXd v(static_cast<Index>(r.j_.size()));
    for (std::size_t i = 0; i < r.j_.size(); ++i) v[static_cast<Index>(i)] = r.at(i).number();
    return v;
  }
  /// Optional vector: absent, null or [] (as written for "not computed") is empty.
  [[nodiscard]] VectorXd vectorOr(const char* k, Index want = -1) const {
    if (!has(k) || (j_.at(k).is_array() && j_.at(k).empty())) return VectorXd();
    return vector(k, want);
  }
  /// rows × cols nested list; `want_cols` < 0: any (all rows equal).
  [[nodiscard]] MatrixXd matrix(const char* k, Index want_rows = -1, Index want_cols = -1) const {
    Reader r = at(k);
    if (!r.j_.is_array()) r.failHere("must be a list of rows");
    const std::size_t rows = r.j_.size();
    if (rows > kMaxList) r.failHere("at most " + std::to_string(kMaxList) + " rows");
    if (want_rows >= 0 && rows != static_cast<std::size_t>(want_rows))
      r.failHere("must have " + std::to_string(want_rows) + " rows");
    std::size_t cols = want_cols >= 0 ? static_cast<std::size_t>(want_cols) : 0;
    if (want_cols < 0 && rows > 0) {
      if (!r.j_[0].is_array()) r.at(std::size_t{0}).failHere("must be a list of numbers (a row)");
      cols = r.j_[0].size();
    }
    if (cols > kMaxList) r.failHere("at most " + std::to_string(kMaxList) + " columns");
    MatrixXd M(static_cast<Index>(rows), static_cast<Index>(cols));
    for (std::size_t i = 0; i < rows; ++i) {
      Reader row = r.at(i);
      if (!row.j_.is_array()) row.failHere("must be a list of numbers (a row)");
      if (row.j_.size() != cols)
        row.failHere("every row must have " + std::to_string(cols) + " entries" +
                     (want_cols >= 0 ? " (one per state)" : " (as the first row)"));
      for (std::size_t c = 0; c < cols; ++c) M(static_cast<Index>(i), static_cast<Index>(c)) = row.at(c).number();
    }
    return M;
  }
  [[nodiscard]] MatrixXd matrixOr(const char* k, Index rows = -1, Index cols = -1) const {
    if (!has(k) || (j_.at(k).is_array() && j_.at(k).empty())) return MatrixXd();
    return matrix(k, rows, cols);
  }
  /// Box {lower, upper}; `dim` < 0: any size (lower and upper equal).
  [[nodiscard]] Box box(const char* k, Index dim = -1) const {
    if (!has(k)) return {};
    Reader r = at(k);
    r.requireObject();
    return r.boxFrom("lower", "upper", dim);
  }
  [[nodiscard]] Box boxFrom(const char* lo_key, const char* up_key, Index dim) const {
    auto emptyList = [&](const char* k) { return has(k) && j_.at(k).is_array() && j_.at(k).empty(); };
    if (emptyList(lo_key) && emptyList(up_key)) return {};  // written for "not set"
    VectorXd lo = vector(lo_key, dim);
    VectorXd up = vector(up_key, lo.size());
    for (Index i = 0; i < lo.size(); ++i)
      if (!(lo[i] <= up[i]))
        at(up_key).at(static_cast<std::size_t>(i)).failHere("must be >= " + std::string(lo_key) + "[" +
                                                            std::to_string(i) + "] = " + fmtNum(lo[i]));
    return Box(lo, up);
  }
  /// H-polytope {H, h} in `dim` coordinates.
  [[nodiscard]] HPolytope poly(const char* k, Index dim) const {
    if (!has(k)) return {};
    Reader r = at(k);
    r.requireObject();
    MatrixXd H = r.matrix("H", -1, dim);
    VectorXd h = r.vector("h", H.rows());
    if (r.has("rows") && r.at("rows").integer(0, static_cast<long long>(kMaxList)) != H.rows())
      r.at("rows").failHere("must equal the number of rows of H (" + std::to_string(H.rows()) + ")");
    return HPolytope(H, h);
  }
  [[noreturn]] void fail(const char* k, const std::string& value, const std::string& rule) const {
    const int l = lines_.find(ipath_ + kSep + k);
    throw InputError(join(k), value, rule, src_, l > 0 ? l : line_);
  }
  [[noreturn]] void failHere(const std::string& rule) const { throw InputError(path_, brief(j_), rule, src_, line_); }
  [[noreturn]] void failHere(const std::string& value, const std::string& rule) const {
    throw InputError(path_, value, rule, src_, line_);
  }

  static constexpr std::size_t kMaxList = 1000000;

 private:
  static std::string rangeRule(long long lo, long long hi) {
    return "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  }
  [[nodiscard]] std::string join(const char* k) const { return path_.empty() ? std::string(k) : path_ + "." + k; }
  const json& j_;
  std::string path_;
  std::string ipath_;
  const std::string& src_;
  const LineMap& lines_;
  int line_ = 1;
};

json variablesJson(const std::vector<VariableInfo>& v) {
  json a = json::array();
  for (const auto& x : v) a.push_back({{"name", x.name}, {"unit", x.unit}, {"angle", x.angle}});
  return a;
}
json textsJson(const std::vector<SourceText>& v) {
  json a = json::array();
  for (const auto& x : v) a.push_back(x.text);
  return a;
}
json definitionJson(const ModelDefinition& d) {
  json j;
  j["name"] = d.name;
  j["description"] = d.description;
  j["file"] = d.file;
  j["states"] = variablesJson(d.states);
  j["inputs"] = variablesJson(d.inputs);
  json p = json::array();
  for (const auto& x : d.parameters)
    p.push_back({{"name", x.name}, {"value", x.value}, {"unit", x.unit}, {"description", x.description}});
  j["parameters"] = p;
  j["equations"] = textsJson(d.equations);
  j["steady_state"] = textsJson(d.steady_state);
  return j;
}
std::vector<VariableInfo> variablesFrom(const Reader& r, const char* k) {
  std::vector<VariableInfo> v;
  const Reader a = r.at(k);
  a.requireArray();
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Reader e = a.at(i);
    v.push_back({e.str("name"), e.strOr("unit", ""), e.flagOr("angle", false)});
  }
  return v;
}
std::vector<SourceText> textsFrom(const Reader& r, const char* k, const std::string& prefix,
                                  const std::vector<VariableInfo>& names, const std::string& file) {
  std::vector<SourceText> v;
  if (!r.has(k)) return v;
  const Reader a = r.at(k);
  a.requireArray();
  for (std::size_t i = 0; i < a.size(); ++i) {
    SourceText t;
    t.text = a.at(i).string();
    t.file = file;
    t.field = prefix + (i < names.size() ? names[i].name : std::to_string(i));
    v.push_back(t);
  }
  return v;
}
std::shared_ptr<const ModelDefinition> definitionFromJson(const Reader& r) {
  ModelDefinition d;
  d.name = r.str("name");
  d.description = r.strOr("description", "");
  d.file = r.strOr("file", "");
  d.states = variablesFrom(r, "states");
  d.inputs = variablesFrom(r, "inputs");
  if (r.has("parameters")) {
    const Reader a = r.at("parameters");
    a.requireArray();
    for (std::size_t i = 0; i < a.size(); ++i) {
      const Reader e = a.at(i);
      d.parameters.push_back({e.str("name"), e.num("value"), e.strOr("unit", ""), e.strOr("description", "")});
    }
  }
  d.equations = textsFrom(r, "equations", "model_definition.equations.", d.states, d.file);
  d.steady_state = textsFrom(r, "steady_state", "model_definition.steady_state.", d.inputs, d.file);
  return std::make_shared<const ModelDefinition>(std::move(d));
}

}  // namespace

std::string toString(TerminalMode m) {
  switch (m) {
    case TerminalMode::kSet: return "set";
    case TerminalMode::kSoft: return "soft";
    case TerminalMode::kNone: return "none";
  }
  return "set";
}
std::string toString(TubeStart s) { return s == TubeStart::kPolytope ? "polytope" : "fixed"; }
TerminalMode parseTerminalMode(const std::string& s) {
  if (s == "set") return TerminalMode::kSet;
  if (s == "soft") return TerminalMode::kSoft;
  if (s == "none") return TerminalMode::kNone;
  throw InputError("mpc.terminal", s, "must be one of set, soft, none");
}
TubeStart parseTubeStart(const std::string& s) {
  if (s == "polytope") return TubeStart::kPolytope;
  if (s == "fixed") return TubeStart::kFixed;
  throw InputError("mpc.tube_start", s, "must be one of polytope, fixed");
}

const NodeDesign* DesignArtifact::node(int id) const {
  for (const auto& n : nodes)
    if (n.id == id) return &n;
  return nullptr;
}

std::string toJson(const DesignArtifact& d) {
  json j;
  j["format_version"] = d.format_version;
  j["problem_hash"] = d.problem_hash;
  j["problem_file"] = d.problem_file;
  j["model"] = d.model;
  json params = json::object();
  for (const auto& [k, v] : d.model_parameters) params[k] = v;
  j["model_parameters"] = params;
  if (d.model_definition) j["model_definition"] = definitionJson(*d.model_definition);
  j["sample_time"] = d.sample_time;
  j["discretization"] = d.discretization;
  j["substeps"] = d.substeps;
  j["state_names"] = d.state_names;
  j["input_names"] = d.input_names;
  j["angle_states"] = d.angle_states;
  j["scheduling_states"] = d.scheduling_states;
  j["scheduling_wrap"] = d.scheduling_wrap;
  j["feasible"] = d.feasible;
  j["objective"] = d.objective;
  j["objective_solver"] = d.objective_solver;
  j["objective_dual_bound"] = d.objective_dual_bound;
  j["lmi_min_block_eigenvalue"] = d.lmi_min_block_eigenvalue;
  j["solver"] = {{"name", d.solver.name}, {"status", d.solver.status}, {"iterations", d.solver.iterations},
                 {"seconds", d.solver.seconds}};
  j["certificate"] = {{"holds", d.certificate.holds},
                      {"worst_margin", d.certificate.worst_margin},
                      {"where", {{"node", d.certificate.node}, {"successor", d.certificate.successor},
                                 {"vertex", d.certificate.vertex}}}};
  j["infeasible_nodes"] = d.infeasible_nodes;
  json edges = json::array();
  for (const auto& [a, b] : d.infeasible_edges) edges.push_back({a, b});
  j["infeasible_edges"] = edges;
  j["diagnosis"] = d.diagnosis;
  j["mpc"] = {{"horizon", d.mpc.horizon},       {"terminal", toString(d.mpc.terminal)},
              {"tube_start", toString(d.mpc.tube_start)}, {"soft_l1", d.mpc.soft_l1},
              {"soft_l2", d.mpc.soft_l2},       {"max_iterations", d.mpc.max_iterations},
              {"tolerance", d.mpc.tolerance}};
  json nodes = json::array();
  for (const auto& n : d.nodes) {
    json o;
    o["id"] = n.id;
    o["theta"] = n.theta.size() == 1 ? json(n.theta[0]) : vec(n.theta);
    o["cell"] = box(n.cell);
    o["successors"] = n.successors;
    o["region"] = {{"lower", vec(n.region.lower)}, {"upper", vec(n.region.upper)},
                   {"input_lower", vec(n.input_region.lower)}, {"input_upper", vec(n.input_region.upper)}};
    o["x_center"] = vec(n.x_center);
    o["u_center"] = vec(n.u_center);
    o["K"] = mat(n.K);
    o["P"] = mat(n.P);
    o["A"] = mat(n.A);
    o["B"] = mat(n.B);
    if (n.jacobian_correction.size() > 0)
      o["jacobian_correction"] = {{"features", "1, parameters, inputs"},
                                  {"terms", n.jacobian_correction.rows() / std::max<Index>(1, n.A.rows())},
                                  {"C", mat(n.jacobian_correction)}};
    o["L"] = mat(n.L);
    o["R"] = mat(n.R);
    o["vertex_count"] = n.vertex_count;
    o["margin"] = n.margin;
    if (n.disturbance.dim() > 0) o["disturbance"] = box(n.disturbance);
    if (!n.disturbance_parts.empty()) {
      json parts = json::array();
      for (const DisturbancePart& w : n.disturbance_parts)
        parts.push_back(json{{"name", w.name}, {"method", w.method}, {"lower", vec(w.box.lower)}, {"upper", vec(w.box.upper)}});
      o["disturbance_parts"] = parts;
    }
    if (n.terminal_set.rows() > 0) o["terminal_set"] = poly(n.terminal_set);
    if (n.input_tightening.size() > 0) o["input_tightening"] = vec(n.input_tightening);
    if (n.tube_offsets.size() > 0) o["tube_offsets"] = vec(n.tube_offsets);
    if (n.tightened_state.rows() > 0) o["tightened_state"] = poly(n.tightened_state);
    nodes.push_back(o);
  }
  j["nodes"] = nodes;
  json s;
  s["computed"] = d.sets.computed;
  s["certified"] = d.sets.certified;
  s["seconds"] = d.sets.seconds;
  s["message"] = d.sets.message;
  if (d.sets.tube != "common") s["tube"] = d.sets.tube;  // absent: common (older artifacts unchanged)
  if (d.sets.rpi.rows() > 0) s["rpi"] = poly(d.sets.rpi);
  if (d.sets.state_constraints.rows() > 0) s["state_constraints"] = poly(d.sets.state_constraints);
  if (d.sets.tightened_state.rows() > 0) s["tightened_state"] = poly(d.sets.tightened_state);
  if (d.sets.input_limits.dim() > 0) s["input_limits"] = box(d.sets.input_limits);
  if (d.sets.input_tightening.size() > 0) s["input_tightening"] = vec(d.sets.input_tightening);
  if (d.sets.input_error.dim() > 0) s["input_error"] = box(d.sets.input_error);
  j["sets"] = s;
  {
    json c;
    c["certified"] = d.certification.certified;
    c["weakest_link"] = d.certification.weakest;
    json links = json::array();
    for (const auto& l : d.certification.links)
      links.push_back({{"name", l.name}, {"method", l.method}, {"holds", l.holds}, {"margin", l.margin}, {"detail", l.detail}});
    c["links"] = links;
    j["certification"] = c;
  }
  return j.dump(2);
}

DesignArtifact designFromJson(const std::string& text, const std::string& source) {
  if (text.size() > kMaxInputBytes)
    throw InputError("", std::to_string(text.size()) + " bytes",
                     "a design artifact is at most " + std::to_string(kMaxInputBytes) + " bytes", source);
  json j;
  LineMap lines;
  parseWithLines(text, source, j, lines);
  const std::string& src = source;
  Reader r(j, "", "", src, lines, 1);
  if (!j.is_object()) r.failHere("a design artifact must be a JSON object (see docs/design-format.md)");
  DesignArtifact d;
  d.format_version = r.integer("format_version", 0, 1000000);
  if (d.format_version != kDesignFormatVersion)
    r.at("format_version").failHere(std::to_string(d.format_version),
           "unsupported; this build reads version " + std::to_string(kDesignFormatVersion));
  d.problem_hash = r.strOr("problem_hash", "");
  d.problem_file = r.strOr("problem_file", "");
  d.model = r.str("model");
  if (r.has("model_parameters")) {
    Reader mp = r.at("model_parameters");
    mp.requireObject();
    for (const auto& [k, v] : mp.raw().items()) d.model_parameters.emplace_back(k, mp.num(k.c_str()));
  }
  if (r.has("model_definition")) d.model_definition = definitionFromJson(r.at("model_definition"));
  d.sample_time = r.num("sample_time", 0.0, 1e6);
  if (!(d.sample_time > 0)) r.at("sample_time").failHere("must be > 0");
  d.discretization = r.str("discretization");
  if (d.discretization != "euler" && d.discretization != "rk4")
    r.at("discretization").failHere("must be euler or rk4");
  d.substeps = r.intOr("substeps", 1, 1, 10000);
  d.state_names = r.strings("state_names");
  d.input_names = r.strings("input_names");
  if (d.state_names.empty() || d.state_names.size() > 64) r.at("state_names").failHere("must list 1 to 64 states");
  if (d.input_names.empty() || d.input_names.size() > 64) r.at("input_names").failHere("must list 1 to 64 inputs");
  const Index n = static_cast<Index>(d.state_names.size());
  const Index mu = static_cast<Index>(d.input_names.size());
  const auto needSize = [&](const char* k, std::size_t got, std::size_t want, const std::string& what) {
    if (got != want)
      r.at(k).failHere(std::to_string(got) + " entries", "must have " + std::to_string(want) + " (" + what + ")");
  };
  d.angle_states = r.has("angle_states") ? r.flags("angle_states") : std::vector<bool>(d.state_names.size(), false);
  needSize("angle_states", d.angle_states.size(), d.state_names.size(), "one per state");
  d.scheduling_states = r.has("scheduling_states") ? r.ints("scheduling_states", 0, n - 1) : std::vector<int>{};
  d.scheduling_wrap = r.has("scheduling_wrap") ? r.flags("scheduling_wrap") : std::vector<bool>{};
  if (r.has("scheduling_wrap"))
    needSize("scheduling_wrap", d.scheduling_wrap.size(), d.scheduling_states.size(), "one per scheduling state");
  d.feasible = r.flag("feasible");
  d.objective = r.numOr("objective", 0.0, -1e300, 1e300);
  d.objective_solver = r.numOr("objective_solver", 0.0, -1e300, 1e300);
  d.objective_dual_bound = r.numOr("objective_dual_bound", 0.0, -1e300, 1e300);
  d.lmi_min_block_eigenvalue = r.numOr("lmi_min_block_eigenvalue", 0.0, -1e300, 1e300);
  if (r.has("solver")) {
    Reader s = r.at("solver");
    s.requireObject();
    d.solver.name = s.strOr("name", "");
    d.solver.status = s.strOr("status", "");
    d.solver.iterations = s.intOr("iterations", 0, 0, 1000000000);
    d.solver.seconds = s.numOr("seconds", 0.0, 0.0, 1e12);
  }
  if (r.has("certificate")) {
    Reader c = r.at("certificate");
    c.requireObject();
    d.certificate.holds = c.flagOr("holds", false);
    d.certificate.worst_margin = c.numOr("worst_margin", 0.0, -1e300, 1e300);
    if (c.has("where")) {
      Reader w = c.at("where");
      w.requireObject();
      d.certificate.node = w.intOr("node", -1, -1, 1000000000);
      d.certificate.successor = w.intOr("successor", -1, -1, 1000000000);
      d.certificate.vertex = w.intOr("vertex", -1, -1, 1000000000);
    }
  }
  d.infeasible_nodes = r.has("infeasible_nodes") ? r.ints("infeasible_nodes", 0, 1000000000) : std::vector<int>{};
  if (r.has("infeasible_edges")) {
    Reader es = r.at("infeasible_edges");
    es.requireArray();
    for (std::size_t i = 0; i < es.size(); ++i) {
      Reader e = es.at(i);
      e.requireArray();
      if (e.size() != 2) e.failHere("entries must be [from, to]");
      d.infeasible_edges.emplace_back(static_cast<int>(e.at(std::size_t{0}).integer(0, 1000000000)),
                                      static_cast<int>(e.at(std::size_t{1}).integer(0, 1000000000)));
    }
  }
  d.diagnosis = r.strOr("diagnosis", "");
  if (r.has("mpc")) {
    Reader m = r.at("mpc");
    m.requireObject();
    // Same ranges as the problem file's mpc section (docs/problem-format.md).
    d.mpc.horizon = m.intOr("horizon", d.mpc.horizon, 1, 1000);
    if (m.has("terminal")) {
      const std::string t = m.str("terminal");
      if (t != "set" && t != "soft" && t != "none") m.at("terminal").failHere("must be one of set, soft, none");
      d.mpc.terminal = parseTerminalMode(t);
    }
    if (m.has("tube_start")) {
      const std::string t = m.str("tube_start");
      if (t != "polytope" && t != "fixed") m.at("tube_start").failHere("must be one of polytope, fixed");
      d.mpc.tube_start = parseTubeStart(t);
    }
    d.mpc.soft_l1 = m.numOr("soft_l1", d.mpc.soft_l1, 0.0, kMaxMagnitude);
    d.mpc.soft_l2 = m.numOr("soft_l2", d.mpc.soft_l2, 0.0, kMaxMagnitude);
    d.mpc.max_iterations = m.intOr("max_iterations", d.mpc.max_iterations, 1, 100000);
    d.mpc.tolerance = m.numOr("tolerance", d.mpc.tolerance, 0.0, 1.0);
    if (!(d.mpc.tolerance > 0)) m.at("tolerance").failHere("must be in (0, 1]");
  }
  const Index ns_dim = static_cast<Index>(d.scheduling_states.size());
  Reader ns = r.at("nodes");
  ns.requireArray();
  if (ns.size() == 0) ns.failHere("must list at least one node");
  std::set<int> ids;
  for (std::size_t i = 0; i < ns.size(); ++i) {
    Reader o = ns.at(i);
    o.requireObject();
    NodeDesign nd;
    nd.id = o.integer("id", 0, 1000000000);
    if (!ids.insert(nd.id).second) o.at("id").failHere("duplicate node id");
    {
      Reader th = o.at("theta");
      if (th.raw().is_number()) {
        nd.theta = VectorXd::Constant(1, th.number());
      } else {
        nd.theta = o.vector("theta");
      }
      if (ns_dim > 0 && nd.theta.size() != ns_dim)
        th.failHere("must have " + std::to_string(ns_dim) + " entries (one per scheduling state)");
    }
    nd.cell = o.box("cell", ns_dim > 0 ? ns_dim : -1);
    nd.successors = o.ints("successors", 0, 1000000000);
    if (o.has("region")) {
      Reader g = o.at("region");
      g.requireObject();
      nd.region = g.boxFrom("lower", "upper", n);
      nd.input_region = g.boxFrom("input_lower", "input_upper", mu);
    }
    nd.x_center = o.vectorOr("x_center", n);
    nd.u_center = o.vectorOr("u_center", mu);
    if (d.feasible) {
      nd.K = o.matrix("K", mu, n);
      nd.P = o.matrix("P", n, n);
      nd.A = o.matrix("A", n, n);
      nd.B = o.matrix("B", n, mu);
      nd.L = o.matrix("L", n, n);
      nd.R = o.matrix("R", mu, mu);
    } else {
      nd.K = o.matrixOr("K", mu, n);
      nd.P = o.matrixOr("P", n, n);
      nd.A = o.matrixOr("A", n, n);
      nd.B = o.matrixOr("B", n, mu);
      nd.L = o.matrixOr("L", n, n);
      nd.R = o.matrixOr("R", mu, mu);
    }
    if (o.has("jacobian_correction")) {
      Reader c = o.at("jacobian_correction");
      c.requireObject();
      const int terms = c.intOr("terms", 0, 1, 100000);
      nd.jacobian_correction = c.matrix("C", terms * n, n + mu);
    }
    nd.vertex_count = o.intOr("vertex_count", 0, 0, 1000000000);
    nd.margin = o.numOr("margin", 0.0, -1e300, 1e300);
    nd.disturbance = o.box("disturbance", n);
    if (o.has("disturbance_parts")) {
      Reader ps = o.at("disturbance_parts");
      ps.requireArray();
      for (std::size_t k = 0; k < ps.size(); ++k) {
        Reader w = ps.at(k);
        DisturbancePart part;
        part.name = w.str("name");
        part.method = w.str("method");
        if (part.method != "given" && part.method != "proved" && part.method != "sampled")
          w.at("method").failHere(part.method, "must be given, proved or sampled");
        part.box = w.boxFrom("lower", "upper", n);
        nd.disturbance_parts.push_back(std::move(part));
      }
    }
    nd.terminal_set = o.poly("terminal_set", n);
    nd.input_tightening = o.vectorOr("input_tightening", 2 * mu);
    nd.tube_offsets = o.vectorOr("tube_offsets");
    nd.tightened_state = o.poly("tightened_state", n);
    d.nodes.push_back(std::move(nd));
  }
  for (std::size_t i = 0; i < d.nodes.size(); ++i)
    for (std::size_t k = 0; k < d.nodes[i].successors.size(); ++k)
      if (d.node(d.nodes[i].successors[k]) == nullptr)
        ns.at(i).at("successors").at(k).failHere("successor of node " + std::to_string(d.nodes[i].id) +
                                                 " is not a node");
  if (r.has("sets")) {
    Reader s = r.at("sets");
    s.requireObject();
    d.sets.computed = s.flagOr("computed", false);
    d.sets.certified = s.flagOr("certified", false);
    d.sets.seconds = s.numOr("seconds", 0.0, 0.0, 1e12);
    d.sets.message = s.strOr("message", "");
    d.sets.rpi = s.poly("rpi", n);
    d.sets.state_constraints = s.poly("state_constraints", n);
    d.sets.tightened_state = s.poly("tightened_state", n);
    d.sets.input_limits = s.box("input_limits", mu);
    d.sets.input_tightening = s.vectorOr("input_tightening", 2 * mu);
    d.sets.input_error = s.box("input_error", mu);
    d.sets.tube = s.strOr("tube", "common");
    if (d.sets.tube != "common" && d.sets.tube != "per_node")
      s.at("tube").failHere(d.sets.tube, "must be common or per_node");
  }
  // Per-node tubes (decision 131): once a tube was computed (sets.rpi present), every node has
  // offsets, one per row of sets.rpi.H, each ≥ 0 (0 ∈ Z_i), and its own tightened box; with a
  // common tube, or a per-node design whose sets stopped before the tube, no node has either.
  const bool per_node = d.sets.tube == "per_node" && d.sets.rpi.rows() > 0;
  for (std::size_t i = 0; i < d.nodes.size(); ++i) {
    const NodeDesign& nd = d.nodes[i];
    const Reader o = ns.at(i);
    if (!per_node) {
      if (nd.tube_offsets.size() > 0)
        o.at("tube_offsets").failHere(std::to_string(nd.tube_offsets.size()) + " entries", "only with sets.tube: per_node and sets.rpi");
      if (nd.tightened_state.rows() > 0)
        o.at("tightened_state").failHere("present", "only with sets.tube: per_node and sets.rpi");
      continue;
    }
    const std::string rows = std::to_string(d.sets.rpi.rows());
    if (!o.has("tube_offsets")) o.fail("tube_offsets", "(missing)", "sets.tube: per_node needs " + rows + " offsets per node");
    if (nd.tube_offsets.size() != d.sets.rpi.rows())
      o.at("tube_offsets").failHere(std::to_string(nd.tube_offsets.size()) + " entries",
                                    "must have " + rows + " entries (one per row of sets.rpi.H)");
    for (Index k = 0; k < nd.tube_offsets.size(); ++k)
      if (!(nd.tube_offsets[k] >= 0.0))
        o.at("tube_offsets").at(static_cast<std::size_t>(k)).failHere("must be >= 0 (the tube contains 0)");
    if (nd.tightened_state.rows() == 0) o.fail("tightened_state", "(missing)", "sets.tube: per_node needs the node's tightened box");
  }
  if (r.has("certification")) {
    // The verdict is recomputed from the links: a file cannot claim more than its links prove.
    Reader c = r.at("certification");
    c.requireObject();
    if (c.has("links")) {
      Reader ls = c.at("links");
      ls.requireArray();
      for (std::size_t i = 0; i < ls.size(); ++i) {
        Reader l = ls.at(i);
        l.requireObject();
        CertificationLink link;
        link.name = l.str("name");
        link.method = l.str("method");
        link.holds = l.flag("holds");
        link.margin = l.numOr("margin", 0.0, -1e300, 1e300);
        link.detail = l.strOr("detail", "");
        d.certification.links.push_back(std::move(link));
      }
    }
  }
  d.certification.close();  // a file without the section: not certified, "no certification report"
  return d;
}

void CertificationReport::close() {
  certified = !links.empty();
  weakest.clear();
  for (const auto& l : links)
    if (!l.proved()) {
      certified = false;
      if (weakest.empty()) weakest = l.name + " (" + l.method + (l.holds ? "" : ", fails") + ")";
    }
  if (links.empty()) weakest = "no certification report";
}

void writeDesignArtifact(const DesignArtifact& d, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw InputError("", path, "cannot be written", path);
  out << toJson(d) << "\n";
  if (!out) throw InputError("", path, "write failed", path);
}

DesignArtifact readDesignArtifact(const std::string& path) {
  return designFromJson(readInputFile(path, "design artifact"), path);
}

}  // namespace tubewalk::core
