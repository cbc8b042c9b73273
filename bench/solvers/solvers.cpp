// Peer QP solvers for bench/solvers: ProxQP dense (proxsuite 0.8.0, header-only) and
// eiquadprog-fast (eiquadprog 1.3.2, TSID's solver), behind a small C ABI that the Rust driver
// (bench/solvers/driver.rs) loads with dlopen. scripts/bench_solvers.sh compiles this file
// twice, into two libraries with the same C functions (never committed as binaries):
//
// * -DPEER_EIQUADPROG: .deps/solvers-build/libpeer_eiquadprog.so, without -march=native: the
//   solver's code is in the wheel's libeiquadprog.so (generic x86-64), and the objects handed to
//   it (Eigen members) must keep the wheel's Eigen ABI (alignment), as in bench/tsid;
// * -DPEER_PROXQP: .deps/solvers-build/libpeer_proxqp.so with -march=native: ProxQP is
//   header-only, so it is compiled here, for this CPU (as our kernels pick AVX2 at run time).
//
// Per QP the driver calls `peer_load` (copies the exported problem, row-major, into the
// solver's own format; not timed) and then `peer_solve` (timed here with steady_clock around the
// solver's call only). One handle per priority level, so that a warm start (ProxQP) follows the
// level's QPs tick after tick, as the controller's backend does.
//
// Problem: min ½ xᵀHx + gᵀx  s.t.  A x = b,  l ≤ C x ≤ u  (infinite bounds passed as ±inf).
//
// * eiquadprog-fast: min ½ xᵀHx + g0ᵀx s.t. CE x + ce0 = 0, CI x + ci0 ≥ 0. Every finite side
//   of a two-sided row becomes one one-sided row (l: C x − l ≥ 0; u: −C x + u ≥ 0), as TSID's
//   wrapper does; infinite sides are left out. No warm start: every call factorises H and
//   starts from the unconstrained minimum (as in TSID). Iterations: getIteratios().
// * ProxQP dense: the first QP of a handle goes through init() (equality-constrained initial
//   guess, ProxQP's default), the next ones through update() (all data, preconditioner kept:
//   update()'s default) with InitialGuessStatus::WARM_START_WITH_PREVIOUS_RESULT. Timed: init/update + solve (wall),
//   and ProxQP's own timer results.info.run_time (setup + solve, compute_timings = true).

#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <vector>

#include <Eigen/Dense>
#if defined(PEER_EIQUADPROG)
#include <eiquadprog/eiquadprog-fast.hpp>
#elif defined(PEER_PROXQP)
#include <proxsuite/proxqp/dense/dense.hpp>
#else
#error "compile with -DPEER_EIQUADPROG or -DPEER_PROXQP"
#endif

namespace {

using Clock = std::chrono::steady_clock;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

double us_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
}

// Copies the equality rows of A (row-major, meq × n) that are not identically zero with a zero
// right-hand side into Aout, bout (resized); returns their number. The condensed level QPs
// carry a higher level's rows that the hard equalities already fix as exact zeros (a hand task
// on a hand in contact); our backend skips them as dependent, eiquadprog-fast refuses them
// (status 4, redundant equalities), so both peers get them removed.
int nonzero_rows(const double* a, const double* b, int meq, int n, MatrixXd& Aout,
                 VectorXd& bout) {
  int m = 0;
  for (int i = 0; i < meq; ++i) {
    bool zero = b[i] == 0.0;
    for (int j = 0; zero && j < n; ++j) zero = a[i * n + j] == 0.0;
    m += !zero;
  }
  Aout.resize(m, n);
  bout.resize(m);
  int r = 0;
  for (int i = 0; i < meq; ++i) {
    bool zero = b[i] == 0.0;
    for (int j = 0; zero && j < n; ++j) zero = a[i * n + j] == 0.0;
    if (zero) continue;
    for (int j = 0; j < n; ++j) Aout(r, j) = a[i * n + j];
    bout[r] = b[i];
    ++r;
  }
  return m;
}

#if defined(PEER_EIQUADPROG)
struct Eiq {
  int n, meq, min;
  eiquadprog::solvers::EiquadprogFast solver;
  MatrixXd H, CE, CI;
  VectorXd g, ce0, ci0, x;
  MatrixXd CIr;  // the one-sided rows of the current QP
  VectorXd ci0r;
  int rows = 0, eq = 0;
  int sized = -1, sized_eq = -1;  // rows the solver was last sized for
  Eiq(int n_, int meq_, int min_) : n(n_), meq(meq_), min(min_), H(n_, n_), CE(meq_, n_),
      CI(2 * min_, n_), g(n_), ce0(meq_), ci0(2 * min_), x(n_) {}

  void load(const double* h, const double* gg, const double* a, const double* b, const double* c,
            const double* l, const double* u) {
    H = Eigen::Map<const RowMat>(h, n, n);
    g = Eigen::Map<const VectorXd>(gg, n);
    eq = nonzero_rows(a, b, meq, n, CE, ce0);
    ce0 = -ce0;
    Eigen::Map<const RowMat> C(c, min, n);
    rows = 0;
    for (int i = 0; i < min; ++i) {
      if (std::isfinite(l[i])) {
        CI.row(rows) = C.row(i);
        ci0[rows] = -l[i];
        ++rows;
      }
      if (std::isfinite(u[i])) {
        CI.row(rows) = -C.row(i);
        ci0[rows] = u[i];
        ++rows;
      }
    }
    CIr = CI.topRows(rows);
    ci0r = ci0.head(rows);
    // The solver is sized for the one-sided rows of this QP (a resize only when they change).
    if (rows != sized || eq != sized_eq) {
      solver.reset(n, eq, rows);
      sized = rows;
      sized_eq = eq;
    }
  }

  // Returns the status (0 = optimal).
  int solve(double* x_out, int* iters, double* wall_us) {
    auto t0 = Clock::now();
    auto status = solver.solve_quadprog(H, g, CE, ce0, CIr, ci0r, x);
    *wall_us = us_since(t0);
    *iters = solver.getIteratios();
    std::memcpy(x_out, x.data(), sizeof(double) * n);
    return static_cast<int>(status);
  }
};

#endif

#if defined(PEER_PROXQP)
struct Prox {
  int n, meq, min;
  std::unique_ptr<proxsuite::proxqp::dense::QP<double>> qp;
  MatrixXd H, A, C;
  VectorXd g, b, l, u;
  bool initialised = false, lost_row = false;
  double eps;
  std::vector<int> keep;  // equality rows passed on (see load)
  Prox(int n_, int meq_, int min_, double eps_abs)
      : n(n_), meq(meq_), min(min_), H(n_, n_), A(meq_, n_), C(min_, n_), g(n_), b(meq_),
        l(min_), u(min_), eps(eps_abs) {}

  void apply_settings() {
    qp->settings.eps_abs = eps;
    qp->settings.eps_rel = 0.0;
    qp->settings.verbose = false;
    qp->settings.compute_timings = true;
    // The first QP starts from ProxQP's default guess (equality-constrained: from zero, ProxQP
    // declares these QPs primal infeasible after one iteration), the next ones from the
    // previous result.
    qp->settings.initial_guess =
        proxsuite::proxqp::InitialGuessStatus::EQUALITY_CONSTRAINED_INITIAL_GUESS;
  }

  void load(const double* h, const double* gg, const double* a, const double* bb,
            const double* c, const double* ll, const double* uu) {
    H = Eigen::Map<const RowMat>(h, n, n);
    g = Eigen::Map<const VectorXd>(gg, n);
    // ProxQP's dimensions are fixed at construction: the zero rows found at the first QP are
    // left out of every QP of this handle (they are the same rows tick after tick).
    auto zero_row = [&](int i) {
      bool zero = bb[i] == 0.0;
      for (int j = 0; zero && j < n; ++j) zero = a[i * n + j] == 0.0;
      return zero;
    };
    if (!initialised) {
      keep.clear();
      for (int i = 0; i < meq; ++i)
        if (!zero_row(i)) keep.push_back(i);
      qp.reset(new proxsuite::proxqp::dense::QP<double>(n, static_cast<int>(keep.size()), min));
      apply_settings();
      A.resize(keep.size(), n);
      b.resize(keep.size());
    }
    for (size_t r = 0; r < keep.size(); ++r) {
      for (int j = 0; j < n; ++j) A(r, j) = a[keep[r] * n + j];
      b[r] = bb[keep[r]];
    }
    // A row left out must stay zero (else this QP is reported as failed).
    lost_row = false;
    for (int i = 0, k = 0; i < meq; ++i) {
      if (k < static_cast<int>(keep.size()) && keep[k] == i) ++k;
      else if (!zero_row(i)) lost_row = true;
    }
    C = Eigen::Map<const RowMat>(c, min, n);
    // ProxQP takes infinite bounds as ±1e20 (its documented convention for "no bound").
    for (int i = 0; i < min; ++i) {
      l[i] = std::isfinite(ll[i]) ? ll[i] : -1e20;
      u[i] = std::isfinite(uu[i]) ? uu[i] : 1e20;
    }
  }

  int solve(double* x_out, int* iters, double* wall_us, double* own_us) {
    auto t0 = Clock::now();
    if (!initialised) {
      qp->init(H, g, A, b, C, l, u);
      initialised = true;
    } else {
      qp->update(H, g, A, b, C, l, u);
    }
    qp->solve();
    *wall_us = us_since(t0);
    qp->settings.initial_guess =
        proxsuite::proxqp::InitialGuessStatus::WARM_START_WITH_PREVIOUS_RESULT;
    *own_us = qp->results.info.run_time;
    *iters = static_cast<int>(qp->results.info.iter);
    std::memcpy(x_out, qp->results.x.data(), sizeof(double) * n);
    if (lost_row) return 99;
    return qp->results.info.status == proxsuite::proxqp::QPSolverOutput::PROXQP_SOLVED ? 0 : 1 +
        static_cast<int>(qp->results.info.status);
  }
};

#endif

#if defined(PEER_EIQUADPROG)
using Solver = Eiq;
const char* const NAME = "eiquadprog-fast 1.3.2";
#else
using Solver = Prox;
const char* const NAME = "ProxQP dense 0.8.0";
#endif

}  // namespace

// The library is built with -fvisibility=hidden (ProxQP's and Eigen's template code stays
// private to it); the C functions are exported.
#define PEER_API __attribute__((visibility("default")))

extern "C" {

// The solver this library holds.
PEER_API const char* peer_name() { return NAME; }

// A solver for QPs of n variables, meq equalities, min two-sided inequalities (eps_abs: ProxQP's
// absolute tolerance; unused by eiquadprog).
PEER_API void* peer_new(int n, int meq, int min, double eps_abs) {
#if defined(PEER_EIQUADPROG)
  (void)eps_abs;
  return new Solver(n, meq, min);
#else
  return new Solver(n, meq, min, eps_abs);
#endif
}

PEER_API void peer_free(void* p) { delete static_cast<Solver*>(p); }

// Copies one QP (row-major H, A, C; ±inf bounds) into the solver's format (not timed).
PEER_API void peer_load(void* p, const double* H, const double* g, const double* A, const double* b,
               const double* C, const double* l, const double* u) {
  static_cast<Solver*>(p)->load(H, g, A, b, C, l, u);
}

// Solves the loaded QP into x. out: [wall µs of the solver call, the solver's own timer in µs
// (ProxQP's run_time; eiquadprog: the wall time again)]. Returns 0 on success.
PEER_API int peer_solve(void* p, double* x, int* iters, double* out) {
#if defined(PEER_EIQUADPROG)
  int s = static_cast<Solver*>(p)->solve(x, iters, &out[0]);
  out[1] = out[0];
  return s;
#else
  return static_cast<Solver*>(p)->solve(x, iters, &out[0], &out[1]);
#endif
}

}  // extern "C"
