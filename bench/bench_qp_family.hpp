#pragma once
/// @file bench_qp_family.hpp
/// Loader of the shared QP benchmark family (bench/data/drone_qp_N*_{hard,soft}.json, copied from the project's shared folder; see its
/// README) for the QP benchmarks: parses once, then `load(k, qp)` copies the per-step data of
/// instance k (A_i, B_i along the walk, tube-start centre e) into a preallocated StageQp — the
/// "per-step load" that the instruction counts include.
#include <tubewalk/runtime/qp.hpp>

#include <nlohmann/json.hpp>

#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace tubewalk::bench {

struct QpFamily {
  int N = 0;
  bool soft = false;
  std::vector<Eigen::Matrix<double, 6, 6>> A;
  std::vector<Eigen::Matrix<double, 6, 2>> B;
  std::vector<int> t0;
  std::vector<Eigen::Matrix<double, 6, 1>> e;
  std::vector<double> objective;
  nlohmann::json meta;

  static std::string path(int N, bool soft) {
    return std::string(TUBEWALK_BENCH_DATA_DIR) + "/drone_qp_N" + std::to_string(N) + (soft ? "_soft" : "_hard") +
           ".json";
  }

  static QpFamily read(int N, bool soft) {
    std::ifstream in(path(N, soft));
    if (!in) throw std::runtime_error("cannot open " + path(N, soft));
    QpFamily f;
    f.meta = nlohmann::json::parse(in);
    f.N = f.meta.at("N").get<int>();
    f.soft = f.meta.at("soft_terminal").get<bool>();
    for (const auto& d : f.meta.at("dynamics")) {
      Eigen::Matrix<double, 6, 6> a;
      Eigen::Matrix<double, 6, 2> b;
      for (int r = 0; r < 6; ++r) {
        for (int c = 0; c < 6; ++c) a(r, c) = d.at("A").at(r).at(c).get<double>();
        for (int c = 0; c < 2; ++c) b(r, c) = d.at("B").at(r).at(c).get<double>();
      }
      f.A.push_back(a);
      f.B.push_back(b);
    }
    for (const auto& inst : f.meta.at("instances")) {
      f.t0.push_back(inst.at("t0").get<int>());
      Eigen::Matrix<double, 6, 1> e;
      for (int r = 0; r < 6; ++r) e(r) = inst.at("e").at(r).get<double>();
      f.e.push_back(e);
      f.objective.push_back(inst.at("reference").at("objective").get<double>());
    }
    f.meta.erase("dynamics");
    f.meta.erase("instances");
    return f;
  }

  [[nodiscard]] std::size_t size() const { return t0.size(); }

  /// Fills the step-invariant data (weights, bounds, polytope, terminal) of `qp`, sized for N.
  template <class Qp>
  void init(Qp& qp) const {
    using S = typename Qp::Scalar;
    qp.resize({6, 2, N, 20, 1});
    for (int i = 0; i < N; ++i) {
      qp.L[i].setZero();
      qp.R[i].setZero();
      for (int k = 0; k < 6; ++k) qp.L[i](k, k) = static_cast<S>(meta["L"][k].get<double>());
      for (int k = 0; k < 2; ++k) {
        qp.R[i](k, k) = static_cast<S>(meta["R"][k].get<double>());
        qp.ulo[i](k) = static_cast<S>(meta["umin"][k].get<double>());
        qp.uhi[i](k) = static_cast<S>(meta["umax"][k].get<double>());
      }
    }
    for (int i = 0; i <= N; ++i)
      for (int k = 0; k < 6; ++k) {
        qp.xlo[i](k) = static_cast<S>(meta["xmin"][k].get<double>());
        qp.xhi[i](k) = static_cast<S>(meta["xmax"][k].get<double>());
      }
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) qp.P(r, c) = static_cast<S>(meta["P"][r][c].get<double>());
    qp.n_start = 20;
    for (int r = 0; r < 20; ++r)
      for (int c = 0; c < 6; ++c) qp.H0(r, c) = static_cast<S>(meta["Hp"][r][c].get<double>());
    qp.h0.setOnes();
    if (soft) {
      qp.terminal = runtime::TerminalKind::kSoftEquality;
      qp.zl.setConstant(static_cast<S>(meta["zl_terminal"].get<double>()));
      qp.zq.setConstant(static_cast<S>(meta["Zq_terminal"].get<double>()));
    }
  }

  /// The per-step load: dynamics along the horizon and the tube-start centre of instance k.
  template <class Qp>
  void load(std::size_t k, Qp& qp) const {
    using S = typename Qp::Scalar;
    const int t = t0[k];
    for (int i = 0; i < N; ++i) {
      qp.A[i] = A[static_cast<std::size_t>(t + i)].template cast<S>();
      qp.B[i] = B[static_cast<std::size_t>(t + i)].template cast<S>();
    }
    qp.e0 = e[k].template cast<S>();
  }
};

}  // namespace tubewalk::bench
