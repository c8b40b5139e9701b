#include "tubewalk/core/design_artifact.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tubewalk/core/error.hpp"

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

/// Reader with the path of the current key, for error messages.
class Reader {
 public:
  Reader(const json& j, std::string path, const std::string& source) : j_(j), path_(std::move(path)), src_(source) {}

  [[nodiscard]] bool has(const char* k) const { return j_.is_object() && j_.contains(k); }
  [[nodiscard]] Reader at(const char* k) const {
    if (!has(k)) fail(k, "", "missing key");
    return Reader(j_.at(k), join(k), src_);
  }
  [[nodiscard]] Reader at(std::size_t i) const {
    return Reader(j_.at(i), path_ + "[" + std::to_string(i) + "]", src_);
  }
  [[nodiscard]] std::size_t size() const { return j_.is_array() ? j_.size() : 0; }
  [[nodiscard]] const json& raw() const { return j_; }

  template <class T>
  T get(const char* k) const {
    Reader r = at(k);
    try {
      return r.j_.get<T>();
    } catch (const json::exception&) {
      fail(k, r.j_.dump(), "wrong type");
    }
  }
  template <class T>
  T getOr(const char* k, T def) const {
    return has(k) ? get<T>(k) : def;
  }
  [[nodiscard]] VectorXd vector(const char* k) const {
    Reader r = at(k);
    if (!r.j_.is_array()) fail(k, r.j_.dump(), "must be a list of numbers");
    VectorXd v(static_cast<Index>(r.j_.size()));
    for (std::size_t i = 0; i < r.j_.size(); ++i) {
      if (!r.j_[i].is_number()) fail(k, r.j_[i].dump(), "must be a number");
      v[static_cast<Index>(i)] = r.j_[i].get<double>();
    }
    return v;
  }
  [[nodiscard]] VectorXd vectorOr(const char* k) const { return has(k) ? vector(k) : VectorXd(); }
  [[nodiscard]] MatrixXd matrix(const char* k) const {
    Reader r = at(k);
    if (!r.j_.is_array()) fail(k, r.j_.dump(), "must be a list of rows");
    const std::size_t rows = r.j_.size();
    const std::size_t cols = rows ? r.j_[0].size() : 0;
    MatrixXd M(static_cast<Index>(rows), static_cast<Index>(cols));
    for (std::size_t i = 0; i < rows; ++i) {
      if (!r.j_[i].is_array() || r.j_[i].size() != cols) fail(k, r.j_[i].dump(), "rows must have equal length");
      for (std::size_t c = 0; c < cols; ++c) {
        if (!r.j_[i][c].is_number()) fail(k, r.j_[i][c].dump(), "must be a number");
        M(static_cast<Index>(i), static_cast<Index>(c)) = r.j_[i][c].get<double>();
      }
    }
    return M;
  }
  [[nodiscard]] MatrixXd matrixOr(const char* k) const { return has(k) ? matrix(k) : MatrixXd(); }
  [[nodiscard]] Box box(const char* k) const {
    if (!has(k)) return {};
    Reader r = at(k);
    VectorXd lo = r.vector("lower"), up = r.vector("upper");
    if (lo.size() != up.size()) r.fail("upper", "", "must have the size of lower");
    return Box(lo, up);
  }
  [[nodiscard]] HPolytope poly(const char* k) const {
    if (!has(k)) return {};
    Reader r = at(k);
    MatrixXd H = r.matrix("H");
    VectorXd h = r.vector("h");
    if (H.rows() != h.size()) r.fail("h", std::to_string(h.size()), "must have one entry per row of H");
    return HPolytope(H, h);
  }
  [[noreturn]] void fail(const char* k, const std::string& value, const std::string& rule) const {
    throw InputError(join(k), value, rule, src_);
  }

 private:
  [[nodiscard]] std::string join(const char* k) const { return path_.empty() ? std::string(k) : path_ + "." + k; }
  const json& j_;
  std::string path_;
  const std::string& src_;
};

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
    nodes.push_back(o);
  }
  j["nodes"] = nodes;
  json s;
  s["computed"] = d.sets.computed;
  s["certified"] = d.sets.certified;
  s["seconds"] = d.sets.seconds;
  s["message"] = d.sets.message;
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
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError("", "", std::string("malformed JSON: ") + e.what(), source);
  }
  const std::string& src = source;
  Reader r(j, "", src);
  DesignArtifact d;
  d.format_version = r.get<int>("format_version");
  if (d.format_version != kDesignFormatVersion)
    r.fail("format_version", std::to_string(d.format_version),
           "unsupported; this build reads version " + std::to_string(kDesignFormatVersion));
  d.problem_hash = r.getOr<std::string>("problem_hash", "");
  d.problem_file = r.getOr<std::string>("problem_file", "");
  d.model = r.get<std::string>("model");
  if (r.has("model_parameters"))
    for (const auto& [k, v] : r.at("model_parameters").raw().items()) {
      if (!v.is_number()) r.fail("model_parameters", v.dump(), "must be numbers");
      d.model_parameters.emplace_back(k, v.get<double>());
    }
  d.sample_time = r.get<double>("sample_time");
  if (!(d.sample_time > 0)) r.fail("sample_time", std::to_string(d.sample_time), "must be > 0");
  d.discretization = r.get<std::string>("discretization");
  if (d.discretization != "euler" && d.discretization != "rk4")
    r.fail("discretization", d.discretization, "must be euler or rk4");
  d.substeps = r.getOr<int>("substeps", 1);
  d.state_names = r.get<std::vector<std::string>>("state_names");
  d.input_names = r.get<std::vector<std::string>>("input_names");
  d.angle_states = r.getOr<std::vector<bool>>("angle_states", std::vector<bool>(d.state_names.size(), false));
  d.scheduling_states = r.getOr<std::vector<int>>("scheduling_states", {});
  d.scheduling_wrap = r.getOr<std::vector<bool>>("scheduling_wrap", {});
  d.feasible = r.get<bool>("feasible");
  d.objective = r.getOr<double>("objective", 0.0);
  d.objective_solver = r.getOr<double>("objective_solver", 0.0);
  d.objective_dual_bound = r.getOr<double>("objective_dual_bound", 0.0);
  d.lmi_min_block_eigenvalue = r.getOr<double>("lmi_min_block_eigenvalue", 0.0);
  if (r.has("solver")) {
    Reader s = r.at("solver");
    d.solver.name = s.getOr<std::string>("name", "");
    d.solver.status = s.getOr<std::string>("status", "");
    d.solver.iterations = s.getOr<int>("iterations", 0);
    d.solver.seconds = s.getOr<double>("seconds", 0.0);
  }
  if (r.has("certificate")) {
    Reader c = r.at("certificate");
    d.certificate.holds = c.getOr<bool>("holds", false);
    d.certificate.worst_margin = c.getOr<double>("worst_margin", 0.0);
    if (c.has("where")) {
      Reader w = c.at("where");
      d.certificate.node = w.getOr<int>("node", -1);
      d.certificate.successor = w.getOr<int>("successor", -1);
      d.certificate.vertex = w.getOr<int>("vertex", -1);
    }
  }
  d.infeasible_nodes = r.getOr<std::vector<int>>("infeasible_nodes", {});
  for (const auto& e : r.getOr<std::vector<std::vector<int>>>("infeasible_edges", {})) {
    if (e.size() != 2) r.fail("infeasible_edges", "", "entries must be [from, to]");
    d.infeasible_edges.emplace_back(e[0], e[1]);
  }
  d.diagnosis = r.getOr<std::string>("diagnosis", "");
  if (r.has("mpc")) {
    Reader m = r.at("mpc");
    d.mpc.horizon = m.getOr<int>("horizon", d.mpc.horizon);
    d.mpc.terminal = parseTerminalMode(m.getOr<std::string>("terminal", "set"));
    d.mpc.tube_start = parseTubeStart(m.getOr<std::string>("tube_start", "polytope"));
    d.mpc.soft_l1 = m.getOr<double>("soft_l1", d.mpc.soft_l1);
    d.mpc.soft_l2 = m.getOr<double>("soft_l2", d.mpc.soft_l2);
    d.mpc.max_iterations = m.getOr<int>("max_iterations", d.mpc.max_iterations);
    d.mpc.tolerance = m.getOr<double>("tolerance", d.mpc.tolerance);
    if (d.mpc.horizon < 1) m.fail("horizon", std::to_string(d.mpc.horizon), "must be >= 1");
  }
  const Index n = static_cast<Index>(d.state_names.size());
  const Index mu = static_cast<Index>(d.input_names.size());
  Reader ns = r.at("nodes");
  for (std::size_t i = 0; i < ns.size(); ++i) {
    Reader o = ns.at(i);
    NodeDesign nd;
    nd.id = o.get<int>("id");
    if (o.raw().at("theta").is_number()) {
      nd.theta = VectorXd::Constant(1, o.get<double>("theta"));
    } else {
      nd.theta = o.vector("theta");
    }
    nd.cell = o.box("cell");
    nd.successors = o.get<std::vector<int>>("successors");
    if (o.has("region")) {
      Reader g = o.at("region");
      nd.region = Box(g.vector("lower"), g.vector("upper"));
      nd.input_region = Box(g.vector("input_lower"), g.vector("input_upper"));
    }
    nd.x_center = o.vectorOr("x_center");
    nd.u_center = o.vectorOr("u_center");
    nd.K = o.matrixOr("K");
    nd.P = o.matrixOr("P");
    nd.A = o.matrixOr("A");
    nd.B = o.matrixOr("B");
    nd.L = o.matrixOr("L");
    nd.R = o.matrixOr("R");
    if (d.feasible) {
      auto need = [&](const char* k, const MatrixXd& M, Index rows, Index cols) {
        if (M.rows() != rows || M.cols() != cols)
          o.fail(k, std::to_string(M.rows()) + "x" + std::to_string(M.cols()),
                 "must be " + std::to_string(rows) + "x" + std::to_string(cols));
      };
      need("K", nd.K, mu, n);
      need("P", nd.P, n, n);
      need("A", nd.A, n, n);
      need("B", nd.B, n, mu);
      need("L", nd.L, n, n);
      need("R", nd.R, mu, mu);
    }
    nd.vertex_count = o.getOr<int>("vertex_count", 0);
    nd.margin = o.getOr<double>("margin", 0.0);
    nd.disturbance = o.box("disturbance");
    if (o.has("disturbance_parts")) {
      Reader ps = o.at("disturbance_parts");
      for (std::size_t k = 0; k < ps.size(); ++k) {
        Reader w = ps.at(k);
        DisturbancePart part;
        part.name = w.get<std::string>("name");
        part.method = w.get<std::string>("method");
        if (part.method != "given" && part.method != "proved" && part.method != "sampled")
          w.fail("method", part.method, "must be given, proved or sampled");
        VectorXd lo = w.vector("lower"), up = w.vector("upper");
        if (lo.size() != up.size()) w.fail("upper", "", "must have the size of lower");
        part.box = Box(lo, up);
        nd.disturbance_parts.push_back(std::move(part));
      }
    }
    nd.terminal_set = o.poly("terminal_set");
    nd.input_tightening = o.vectorOr("input_tightening");
    d.nodes.push_back(std::move(nd));
  }
  for (const auto& nd : d.nodes)
    for (int s : nd.successors)
      if (d.node(s) == nullptr)
        throw InputError("nodes.successors", std::to_string(s),
                         "successor of node " + std::to_string(nd.id) + " is not a node", source);
  if (r.has("sets")) {
    Reader s = r.at("sets");
    d.sets.computed = s.getOr<bool>("computed", false);
    d.sets.certified = s.getOr<bool>("certified", false);
    d.sets.seconds = s.getOr<double>("seconds", 0.0);
    d.sets.message = s.getOr<std::string>("message", "");
    d.sets.rpi = s.poly("rpi");
    d.sets.state_constraints = s.poly("state_constraints");
    d.sets.tightened_state = s.poly("tightened_state");
    d.sets.input_limits = s.box("input_limits");
    d.sets.input_tightening = s.vectorOr("input_tightening");
    d.sets.input_error = s.box("input_error");
    if (d.sets.input_error.dim() != 0 && d.sets.input_error.dim() != d.sets.input_limits.dim() && d.sets.input_limits.dim() != 0)
      s.fail("input_error", std::to_string(d.sets.input_error.dim()) + " entries", "must have the size of input_limits");
  }
  if (r.has("certification")) {
    // The verdict is recomputed from the links: a file cannot claim more than its links prove.
    Reader c = r.at("certification");
    if (c.has("links")) {
      Reader ls = c.at("links");
      if (!ls.raw().is_array()) c.fail("links", "", "must be a list");
      for (std::size_t i = 0; i < ls.size(); ++i) {
        Reader l = ls.at(i);
        CertificationLink link;
        link.name = l.get<std::string>("name");
        link.method = l.get<std::string>("method");
        link.holds = l.get<bool>("holds");
        link.margin = l.getOr<double>("margin", 0.0);
        link.detail = l.getOr<std::string>("detail", "");
        d.certification.links.push_back(std::move(link));
      }
    }
    d.certification.close();
  }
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
  std::ifstream in(path);
  if (!in) throw InputError("", path, "cannot be read", path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return designFromJson(ss.str(), path);
}

}  // namespace tubewalk::core
