// CSDP 6.2 driver. easy_sdp() reads param.csdp from the working directory and prints; this file
// performs the same set-up steps itself (work storage, sparsity flags, cross links, fill, entry
// sort, initial point) and calls sdp() with print level 0 and parameters set in code. CSDP uses
// 1-based arrays and upper-triangle sparse constraint blocks; every array handed to free_prob()
// is allocated with malloc.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <new>
#include <tuple>

#include "tubewalk/core/budget.hpp"
#include "tubewalk/design/sdp.hpp"

extern "C" {
#include <csdp/declarations.h>
}

namespace {
thread_local int g_csdp_iterations = 0;
thread_local const std::string* g_csdp_label = nullptr;  // progress label of the running solve
thread_local bool g_csdp_stopped = false;
thread_local std::chrono::steady_clock::time_point g_csdp_last_report;
}  // namespace

// CSDP calls user_exit() once per iteration (lib/user_exit.c returns 0). Defining it here
// interposes the library's no-op: it counts iterations, reports them to the active progress sink
// (core/budget.hpp) and stops the solver (CSDP return code 10) once the active time budget has
// run out. Without an active budget it never stops the solver.
extern "C" int user_exit(int /*n*/, int /*k*/, struct blockmatrix /*C*/, double* /*a*/, double dobj,
                         double pobj, double /*constant_offset*/, struct constraintmatrix* /*constraints*/,
                         struct blockmatrix /*X*/, double* /*y*/, struct blockmatrix /*Z*/,
                         struct paramstruc /*params*/) {
  ++g_csdp_iterations;
  const auto now = std::chrono::steady_clock::now();
  // Progress at most every 0.5 s per solve (and for the first iteration).
  if (tubewalk::core::activeBudget() != nullptr &&
      (g_csdp_iterations == 1 || now - g_csdp_last_report >= std::chrono::milliseconds(500))) {
    g_csdp_last_report = now;
    char buf[160];
    std::snprintf(buf, sizeof buf, "SDP iteration %d, primal %.6g, dual %.6g", g_csdp_iterations, pobj, dobj);
    tubewalk::core::reportProgress(g_csdp_label != nullptr && !g_csdp_label->empty() ? *g_csdp_label + ": " + buf
                                                                                     : std::string(buf));
  }
  if (tubewalk::core::budgetExpired()) {
    g_csdp_stopped = true;
    return 1;
  }
  return 0;
}

namespace tubewalk::design {
namespace {

template <class T>
T* cmalloc(std::size_t count) {
  void* p = std::malloc(sizeof(T) * std::max<std::size_t>(count, 1));
  if (p == nullptr) throw std::bad_alloc();
  return static_cast<T*>(p);
}

std::string csdpWord(int ret) {
  switch (ret) {
    case 0: return "solved";
    case 1: return "primal infeasible";
    case 2: return "dual infeasible";
    case 3: return "reduced accuracy";
    case 4: return "maximum iterations";
    case 5: return "stuck at edge of primal feasibility";
    case 6: return "stuck at edge of dual infeasibility";
    case 7: return "lack of progress";
    case 8: return "X, Z or O singular";
    case 9: return "NaN or Inf";
    case 10: return "stopped";
    default: return "error";
  }
}

class CsdpBackend final : public SdpBackend {
 public:
  [[nodiscard]] std::string name() const override { return "csdp"; }
  // Not thread-safe in practice: two concurrent sdp() calls (std::thread or TBB workers) crashed
  // in op_o (SIGSEGV, Debian's libsdp 6.2 with OpenBLAS), so components are solved in turn.
  [[nodiscard]] bool threadSafe() const override { return false; }

  [[nodiscard]] SdpSolution solve(const SdpProblem& prob, const SdpOptions& options) override {
    options.validate();
    const auto t0 = std::chrono::steady_clock::now();
    SdpSolution sol;
    sol.y = VectorXd::Zero(prob.variableCount());
    auto finish = [&](SdpSolution& s) {
      s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      return s;
    };

    // Merge duplicate entries and drop variables that appear in no block (they are free; with
    // a zero cost they are fixed to 0, with a non-zero cost the problem is unbounded).
    using Key = std::tuple<int, int, int>;
    std::vector<std::map<Key, double>> merged(static_cast<std::size_t>(prob.variableCount()));
    for (int i = 0; i < prob.variableCount(); ++i)
      for (const auto& e : prob.coefficient[static_cast<std::size_t>(i)])
        merged[static_cast<std::size_t>(i)][{e.block, e.row, e.col}] += e.value;
    std::vector<int> used;
    for (int i = 0; i < prob.variableCount(); ++i) {
      auto& m = merged[static_cast<std::size_t>(i)];
      for (auto it = m.begin(); it != m.end();) it = (it->second == 0.0) ? m.erase(it) : std::next(it);
      if (!m.empty()) {
        used.push_back(i);
      } else if (prob.c[i] != 0.0) {
        sol.status = SdpStatus::kUnbounded;
        sol.solver_status = "csdp: not called (variable " + std::to_string(i) + " is free with non-zero cost)";
        return finish(sol);
      }
    }
    const int k = static_cast<int>(used.size());
    const int nb = prob.blockCount();
    if (nb == 0 || k == 0) {
      sol.status = SdpStatus::kInvalid;
      sol.solver_status = "csdp: not called (no blocks or no variables)";
      return finish(sol);
    }
    int n = 0;
    for (int s : prob.block_sizes) n += s;

    // C = −F_0, dense symmetric blocks (Fortran order, ijtok).
    struct blockmatrix C;
    C.nblocks = nb;
    C.blocks = cmalloc<struct blockrec>(static_cast<std::size_t>(nb) + 1);
    for (int b = 1; b <= nb; ++b) {
      const int s = prob.block_sizes[static_cast<std::size_t>(b - 1)];
      C.blocks[b].blockcategory = MATRIX;
      C.blocks[b].blocksize = s;
      C.blocks[b].data.mat = cmalloc<double>(static_cast<std::size_t>(s) * static_cast<std::size_t>(s));
      std::fill_n(C.blocks[b].data.mat, static_cast<std::size_t>(s) * static_cast<std::size_t>(s), 0.0);
    }
    for (const auto& e : prob.constant) {
      const int s = prob.block_sizes[static_cast<std::size_t>(e.block)];
      double* M = C.blocks[e.block + 1].data.mat;
      M[ijtok(e.row + 1, e.col + 1, s)] -= e.value;
      if (e.row != e.col) M[ijtok(e.col + 1, e.row + 1, s)] -= e.value;
    }
    double* a = cmalloc<double>(static_cast<std::size_t>(k) + 1);
    a[0] = 0.0;
    auto* constraints = cmalloc<struct constraintmatrix>(static_cast<std::size_t>(k) + 1);
    constraints[0].blocks = nullptr;
    for (int ci = 1; ci <= k; ++ci) {
      const int var = used[static_cast<std::size_t>(ci - 1)];
      a[ci] = prob.c[var];
      constraints[ci].blocks = nullptr;
      const auto& m = merged[static_cast<std::size_t>(var)];
      // One sparseblock per block, prepended (the list order is free).
      auto it = m.begin();
      while (it != m.end()) {
        const int blk = std::get<0>(it->first);
        auto end = it;
        int count = 0;
        while (end != m.end() && std::get<0>(end->first) == blk) {
          ++end;
          ++count;
        }
        auto* sb = cmalloc<struct sparseblock>(1);
        sb->next = constraints[ci].blocks;
        sb->nextbyblock = nullptr;
        sb->entries = cmalloc<double>(static_cast<std::size_t>(count) + 1);
        sb->iindices = cmalloc<int>(static_cast<std::size_t>(count) + 1);
        sb->jindices = cmalloc<int>(static_cast<std::size_t>(count) + 1);
        sb->numentries = count;
        sb->blocknum = blk + 1;
        sb->blocksize = prob.block_sizes[static_cast<std::size_t>(blk)];
        sb->constraintnum = ci;
        sb->issparse = 1;
        int q = 1;
        for (; it != end; ++it, ++q) {
          sb->iindices[q] = std::get<1>(it->first) + 1;
          sb->jindices[q] = std::get<2>(it->first) + 1;
          sb->entries[q] = it->second;
        }
        constraints[ci].blocks = sb;
      }
    }

    // Set-up steps of easy_sdp (without its parameter file, prints and exits).
    for (int i = 1; i <= k; ++i)
      for (struct sparseblock* p = constraints[i].blocks; p != nullptr; p = p->next) {
        const double kk = k, ne = p->numentries, bs = p->blocksize;
        p->issparse = (kk * kk * ne * ne > 0.125 * kk * bs * bs * bs && p->numentries > 5) ? 0 : 1;
        p->nextbyblock = nullptr;
      }
    // Cross links: for every block, its sparse blocks in increasing constraint order (one pass,
    // linear in the number of entries; easy_sdp's search over later constraints is quadratic and
    // dominated the set-up of large LMIs).
    {
      std::vector<struct sparseblock*> last(static_cast<std::size_t>(nb) + 1, nullptr);
      for (int i = 1; i <= k; ++i)
        for (struct sparseblock* p = constraints[i].blocks; p != nullptr; p = p->next) {
          struct sparseblock*& l = last[static_cast<std::size_t>(p->blocknum)];
          if (l != nullptr) l->nextbyblock = p;
          l = p;
        }
    }

    struct blockmatrix work1, work2, work3, bestx, bestz, cholxinv, cholzinv, Zi, dZ, dX;
    alloc_mat(C, &work1);
    alloc_mat(C, &work2);
    alloc_mat(C, &work3);
    alloc_mat_packed(C, &bestx);
    alloc_mat_packed(C, &bestz);
    alloc_mat_packed(C, &cholxinv);
    alloc_mat_packed(C, &cholzinv);
    alloc_mat(C, &Zi);
    alloc_mat(C, &dZ);
    alloc_mat(C, &dX);
    const std::size_t nk = static_cast<std::size_t>(std::max(n, k)) + 1;
    std::vector<double*> wv;
    for (int i = 0; i < 9; ++i) wv.push_back(cmalloc<double>(nk));  // workvec1..8, diagO
    double* besty = cmalloc<double>(static_cast<std::size_t>(k) + 1);
    double* rhs = cmalloc<double>(static_cast<std::size_t>(k) + 1);
    double* dy = cmalloc<double>(static_cast<std::size_t>(k) + 1);
    double* dy1 = cmalloc<double>(static_cast<std::size_t>(k) + 1);
    double* Fp = cmalloc<double>(static_cast<std::size_t>(k) + 1);
    const int ldam = (k % 2 == 0) ? k + 1 : k;
    double* O = cmalloc<double>(static_cast<std::size_t>(ldam) * static_cast<std::size_t>(ldam));
    auto** byblocks = cmalloc<struct sparseblock*>(static_cast<std::size_t>(nb) + 1);
    for (int i = 0; i <= nb; ++i) byblocks[i] = nullptr;
    for (int i = 1; i <= k; ++i)
      for (struct sparseblock* p = constraints[i].blocks; p != nullptr; p = p->next)
        if (byblocks[p->blocknum] == nullptr) byblocks[p->blocknum] = p;

    struct constraintmatrix fill;
    makefill(k, C, constraints, &fill, work1, 0);
    sort_entries(k, C, constraints);

    struct blockmatrix X, Z;
    double* y = nullptr;
    initsoln(n, k, C, a, constraints, &X, &y, &Z);

    struct paramstruc params;
    params.axtol = options.tolerance;
    params.atytol = options.tolerance;
    params.objtol = options.tolerance;
    params.pinftol = 1.0e8;
    params.dinftol = 1.0e8;
    params.maxiter = options.max_iterations;
    params.minstepfrac = 0.90;
    params.maxstepfrac = 0.97;
    params.minstepp = 1.0e-8;
    params.minstepd = 1.0e-8;
    params.usexzgap = 1;
    params.tweakgap = 0;
    params.affine = 0;
    params.perturbobj = 1;
    params.fastmode = 0;

    double pobj = 0.0, dobj = 0.0;
    g_csdp_iterations = 0;
    g_csdp_stopped = false;
    g_csdp_label = &options.label;
    const int ret = sdp(n, k, C, a, 0.0, constraints, byblocks, fill, X, y, Z, cholxinv, cholzinv, &pobj, &dobj, work1,
                        work2, work3, wv[0], wv[1], wv[2], wv[3], wv[4], wv[5], wv[6], wv[7], wv[8], bestx, besty, bestz,
                        Zi, O, rhs, dZ, dX, dy, dy1, Fp, 0, params);
    sol.iterations = g_csdp_iterations;
    g_csdp_label = nullptr;

    for (int ci = 1; ci <= k; ++ci) sol.y[used[static_cast<std::size_t>(ci - 1)]] = y[ci];
    // CSDP's primal is max tr(C X) = max −tr(F_0 X); its dual objective aᵀy is ours.
    sol.dual_objective = dobj;
    sol.primal_objective = pobj;
    sol.solver_status = "csdp: " + std::to_string(ret) + " (" + csdpWord(ret) + ")";
    if (g_csdp_stopped) sol.solver_status = "csdp: 10 (stopped: time limit)";
    switch (ret) {
      case 0: sol.status = SdpStatus::kOptimal; break;
      case 1: sol.status = SdpStatus::kUnbounded; break;
      case 2: sol.status = SdpStatus::kInfeasible; break;
      case 3: sol.status = SdpStatus::kInaccurate; break;
      default: sol.status = SdpStatus::kFailed; break;
    }

    // Free everything.
    free_mat(work1);
    free_mat(work2);
    free_mat(work3);
    free_mat_packed(bestx);
    free_mat_packed(bestz);
    free_mat_packed(cholxinv);
    free_mat_packed(cholzinv);
    free_mat(Zi);
    free_mat(dZ);
    free_mat(dX);
    for (double* p : wv) std::free(p);
    std::free(besty);
    std::free(rhs);
    std::free(dy);
    std::free(dy1);
    std::free(Fp);
    std::free(O);
    std::free(byblocks);
    for (struct sparseblock* p = fill.blocks; p != nullptr;) {
      std::free(p->entries);
      std::free(p->iindices);
      std::free(p->jindices);
      struct sparseblock* old = p;
      p = p->next;
      std::free(old);
    }
    free_prob(n, k, C, a, constraints, X, y, Z);
    return finish(sol);
  }
};

}  // namespace

std::unique_ptr<SdpBackend> makeCsdpBackend() { return std::make_unique<CsdpBackend>(); }

}  // namespace tubewalk::design
