#pragma once
/// @file qp_json_reader.hpp
/// Test-side reader of QP.json (`tubewalk qp-dump`, docs/qp-format.md): the sparse QP and the
/// stored primal-dual point, with null read as ±infinity for the bounds. Kept out of runtime's
/// public headers (nlohmann types).
#include <tubewalk/runtime/qp.hpp>

#include <nlohmann/json.hpp>

#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>

namespace tubewalk::test {

struct QpDump {
  runtime::SparseQp qp;
  runtime::SparsePoint point;  ///< empty when the stored status is not usable
  std::string status;
  int iterations = 0;
  nlohmann::json doc;          ///< the whole file (source, stage data)
};

inline QpDump readQpDump(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  QpDump d;
  d.doc = nlohmann::json::parse(in);
  if (d.doc.at("format") != "tubewalk-qp" || d.doc.at("version") != 1) throw std::runtime_error(path + ": not a tubewalk-qp v1 file");
  const auto& q = d.doc.at("qp");
  const double inf = std::numeric_limits<double>::infinity();
  auto numbers = [](const nlohmann::json& a, double null_value) {
    std::vector<double> v;
    for (const auto& x : a) v.push_back(x.is_null() ? null_value : x.get<double>());
    return v;
  };
  auto trip = [](const nlohmann::json& m) {
    std::vector<runtime::Triplet> t;
    for (const auto& e : m.at("triplets")) t.push_back({e.at(0).get<int>(), e.at(1).get<int>(), e.at(2).get<double>()});
    return t;
  };
  const auto& st = d.doc.at("stage");
  d.qp.n = st.at("n").get<int>();
  d.qp.m = st.at("m").get<int>();
  d.qp.horizon = st.at("horizon").get<int>();
  d.qp.n_vars = q.at("n_vars").get<int>();
  d.qp.H = trip(q.at("H"));
  d.qp.g = numbers(q.at("g"), 0.0);
  d.qp.lb = numbers(q.at("lb"), -inf);
  d.qp.ub = numbers(q.at("ub"), inf);
  d.qp.n_eq = q.at("n_eq").get<int>();
  d.qp.A_eq = trip(q.at("A_eq"));
  d.qp.b_eq = numbers(q.at("b_eq"), 0.0);
  d.qp.n_ineq = q.at("n_ineq").get<int>();
  d.qp.G = trip(q.at("G"));
  d.qp.h = numbers(q.at("h"), 0.0);
  const auto& s = d.doc.at("solution");
  d.status = s.at("status").get<std::string>();
  d.iterations = s.at("iterations").get<int>();
  if (s.at("usable").get<bool>()) {
    d.point.z = numbers(s.at("z"), 0.0);
    d.point.y = numbers(s.at("y"), 0.0);
    d.point.mu = numbers(s.at("mu"), 0.0);
    d.point.lam_lo = numbers(s.at("lam_lo"), 0.0);
    d.point.lam_hi = numbers(s.at("lam_hi"), 0.0);
  }
  return d;
}

}  // namespace tubewalk::test
