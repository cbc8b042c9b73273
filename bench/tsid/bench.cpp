// TSID 1.10.0 whole-body inverse-dynamics tick, timed in C++ against the libtsid wheel.
//
// Built as a shared library (libtsid_tick.so) that bench_tsid.py loads with ctypes, so that the
// C++ and the Python ticks run in one process, in interleaved blocks, under the same load.
//
// A handle is one robot (a CFG written by `bench_tsid.py setup`: URDF, foot frames, torso frame,
// sole rectangle, standing q0) and one variant (torso orientation task and actuation bounds on or
// off), with its own formulation, solver and state. A tick is
//   computeProblemData(t, q, v) -> solver.solve(hqp) -> getActuatorForces(sol)
// timed with steady_clock around each call; unless `fixed`, the state is then integrated with the
// solution's accelerations (dt = 1 ms). Separately (tsid_tick_probe), the QP of the current state
// is copied out of the solver and solved again by a standalone EiquadprogFast, which gives the
// share of the solve spent inside eiquadprog. Parameters must match bench_tsid.py (README.md).

#include <tsid/contacts/contact-6d.hpp>
#include <tsid/formulations/inverse-dynamics-formulation-acc-force.hpp>
#include <tsid/robots/robot-wrapper.hpp>
#include <tsid/solvers/solver-HQP-eiquadprog-fast.hpp>
#include <tsid/tasks/task-actuation-bounds.hpp>
#include <tsid/tasks/task-com-equality.hpp>
#include <tsid/tasks/task-joint-posture.hpp>
#include <tsid/tasks/task-se3-equality.hpp>
#include <tsid/trajectories/trajectory-euclidian.hpp>
#include <tsid/trajectories/trajectory-se3.hpp>

#include <pinocchio/algorithm/joint-configuration.hpp>

#include <eiquadprog/eiquadprog-fast.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <exception>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace {

constexpr double kMu = 0.3, kFmin = 5.0, kFmax = 1000.0, kWForceReg = 1e-5;
constexpr double kKpContact = 10.0;
constexpr double kKpCom = 10.0, kWCom = 1.0;
constexpr double kKpTorso = 50.0, kWTorso = 1.0;
constexpr double kKpPosture = 5.0, kWPosture = 1e-3;
constexpr double kWActBounds = 1.0;
constexpr double kDt = 1e-3;

using Vec = Eigen::VectorXd;
using Clock = std::chrono::steady_clock;

struct Cfg {
  std::string name, urdf, left, right, torso;
  double sole[5] = {0, 0, 0, 0, 0};  // x min, x max, y min, y max, z
  Vec q0;
};

Cfg read_cfg(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  Cfg c;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string key;
    ss >> key;
    if (key == "name") ss >> c.name;
    else if (key == "urdf") ss >> c.urdf;
    else if (key == "left") ss >> c.left;
    else if (key == "right") ss >> c.right;
    else if (key == "torso") ss >> c.torso;
    else if (key == "sole") for (double& s : c.sole) ss >> s;
    else if (key == "q0") {
      std::vector<double> v;
      double x;
      while (ss >> x) v.push_back(x);
      c.q0 = Eigen::Map<Vec>(v.data(), static_cast<Eigen::Index>(v.size()));
    }
  }
  if (c.name.empty() || c.urdf.empty() || c.q0.size() == 0) throw std::runtime_error("bad " + path);
  return c;
}

double thread_cpu_us() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e6 + ts.tv_nsec * 1e-3;
}

// Declared so that the formulation (which refers to the tasks and contacts) and the solver are
// destroyed first and the robot last.
struct Setup {
  std::unique_ptr<tsid::robots::RobotWrapper> robot;
  std::vector<std::unique_ptr<tsid::contacts::Contact6d>> contacts;
  std::unique_ptr<tsid::tasks::TaskComEquality> com;
  std::unique_ptr<tsid::tasks::TaskJointPosture> posture;
  std::unique_ptr<tsid::tasks::TaskSE3Equality> torso;
  std::unique_ptr<tsid::tasks::TaskActuationBounds> bounds;
  std::unique_ptr<tsid::trajectories::TrajectoryEuclidianConstant> traj_com, traj_posture;
  std::unique_ptr<tsid::trajectories::TrajectorySE3Constant> traj_torso;
  std::unique_ptr<tsid::InverseDynamicsFormulationAccForce> form;
  std::unique_ptr<tsid::solvers::SolverHQuadProgFast> solver;
  Eigen::Vector3d com_ref;
};

Setup build(const Cfg& c, bool with_torso, bool with_bounds) {
  using namespace tsid;
  Setup s;
  std::vector<std::string> dirs;
  s.robot = std::make_unique<robots::RobotWrapper>(c.urdf, dirs,
                                                   pinocchio::JointModelFreeFlyer(), false);
  auto& robot = *s.robot;
  const auto& model = robot.model();
  const int na = robot.na();
  if (c.q0.size() != model.nq) throw std::runtime_error("q0 size mismatch for " + c.name);
  s.form = std::make_unique<InverseDynamicsFormulationAccForce>("tsid", robot, false);
  auto& form = *s.form;
  Vec v0 = Vec::Zero(robot.nv());
  form.computeProblemData(0.0, c.q0, v0);
  auto& data = form.data();

  Eigen::Matrix<double, 3, 4> pts;
  const double* so = c.sole;
  pts << so[0], so[0], so[1], so[1],  //
      so[2], so[3], so[2], so[3],      //
      so[4], so[4], so[4], so[4];
  Eigen::Vector3d normal(0, 0, 1);
  for (const std::string* fn : {&c.left, &c.right}) {
    auto ct = std::make_unique<contacts::Contact6d>("contact_" + *fn, robot, *fn, pts, normal, kMu,
                                                    kFmin, kFmax);
    ct->Kp(kKpContact * Vec::Ones(6));
    ct->Kd(2.0 * std::sqrt(kKpContact) * Vec::Ones(6));
    ct->setReference(robot.framePosition(data, model.getFrameId(*fn)));
    form.addRigidContact(*ct, kWForceReg);  // motion as a level-0 equality
    s.contacts.push_back(std::move(ct));
  }

  s.com = std::make_unique<tasks::TaskComEquality>("task-com", robot);
  s.com->Kp(kKpCom * Vec::Ones(3));
  s.com->Kd(2.0 * std::sqrt(kKpCom) * Vec::Ones(3));
  form.addMotionTask(*s.com, kWCom, 1, 0.0);
  s.com_ref = robot.com(data);
  s.traj_com = std::make_unique<trajectories::TrajectoryEuclidianConstant>("traj-com", s.com_ref);
  s.com->setReference(s.traj_com->computeNext());

  s.posture = std::make_unique<tasks::TaskJointPosture>("task-posture", robot);
  s.posture->Kp(kKpPosture * Vec::Ones(na));
  s.posture->Kd(2.0 * std::sqrt(kKpPosture) * Vec::Ones(na));
  form.addMotionTask(*s.posture, kWPosture, 1, 0.0);
  s.traj_posture = std::make_unique<trajectories::TrajectoryEuclidianConstant>(
      "traj-posture", c.q0.tail(na));
  s.posture->setReference(s.traj_posture->computeNext());

  if (with_torso) {
    s.torso = std::make_unique<tasks::TaskSE3Equality>("task-torso", robot, c.torso);
    s.torso->Kp(kKpTorso * Vec::Ones(6));
    s.torso->Kd(2.0 * std::sqrt(kKpTorso) * Vec::Ones(6));
    Vec mask(6);
    mask << 0, 0, 0, 1, 1, 1;
    s.torso->setMask(mask);
    form.addMotionTask(*s.torso, kWTorso, 1, 0.0);
    s.traj_torso = std::make_unique<trajectories::TrajectorySE3Constant>(
        "traj-torso", robot.framePosition(data, model.getFrameId(c.torso)));
    trajectories::TrajectorySample sample = s.traj_torso->computeNext();
    s.torso->setReference(sample);
  }
  if (with_bounds) {
    Vec tau_max = model.effortLimit.tail(na);
    s.bounds = std::make_unique<tasks::TaskActuationBounds>("task-actuation-bounds", robot);
    s.bounds->setBounds(-tau_max, tau_max);
    form.addActuationTask(*s.bounds, kWActBounds, 0, 0.0);
  }
  s.solver = std::make_unique<solvers::SolverHQuadProgFast>("qp-solver");
  s.solver->resize(form.nVar(), form.nEq(), form.nIn());
  return s;
}

struct Bench {
  Cfg cfg;
  Setup s;
  bool fixed = false;
  Vec q, v, dv, tau0;
  double t = 0;
  eiquadprog::solvers::EiquadprogFast eq;
  Vec x_eq;
  bool eq_ready = false;
  long ci_rows = 0, ce_rows = 0;
  long ticks = 0, failures = 0;
  double max_dv = 0, max_x_diff = 0;
};

// Runs n ticks; if out != nullptr, writes per tick (row-major n x 6): tick, problem, solve,
// actuator forces (wall, µs), the tick's thread CPU time (µs) and eiquadprog's iterations.
void run_block(Bench& b, int n, double* out) {
  auto& form = *b.s.form;
  auto& solver = *b.s.solver;
  const auto& model = b.s.robot->model();
  auto us = [](Clock::duration d) { return std::chrono::duration<double, std::micro>(d).count(); };
  for (int i = 0; i < n; ++i) {
    const double cpu0 = thread_cpu_us();
    const auto c0 = Clock::now();
    const tsid::solvers::HQPData& hqp = form.computeProblemData(b.t, b.q, b.v);
    const auto c1 = Clock::now();
    const tsid::solvers::HQPOutput& sol = solver.solve(hqp);
    const auto c2 = Clock::now();
    const Vec& tau = form.getActuatorForces(sol);
    const auto c3 = Clock::now();
    const double cpu1 = thread_cpu_us();

    if (sol.status != tsid::solvers::HQP_STATUS_OPTIMAL) ++b.failures;
    b.dv = form.getAccelerations(sol);
    if (b.ticks == 0) b.tau0 = tau;
    b.max_dv = std::max(b.max_dv, b.dv.cwiseAbs().maxCoeff());
    ++b.ticks;
    if (out) {
      double* r = out + 6 * i;
      r[0] = us(c3 - c0);
      r[1] = us(c1 - c0);
      r[2] = us(c2 - c1);
      r[3] = us(c3 - c2);
      r[4] = cpu1 - cpu0;
      r[5] = sol.iterations;
    }
    if (!b.fixed) {
      b.v += kDt * b.dv;
      b.q = pinocchio::integrate(model, b.q, kDt * b.v);
      b.t += kDt;
    }
  }
}

// n times at the current state (which is left unchanged): builds and solves the tick's QP, copies
// it out of the solver and solves it again with a standalone eiquadprog-fast. Writes per call
// (row-major n x 3): that standalone solve's wall time (µs), its iterations and active-set size.
// Kept apart from run_block so that the extra solve does not disturb the timed ticks' caches.
void probe_block(Bench& b, int n, double* out) {
  auto& form = *b.s.form;
  auto& solver = *b.s.solver;
  auto us = [](Clock::duration d) { return std::chrono::duration<double, std::micro>(d).count(); };
  for (int i = 0; i < n; ++i) {
    const tsid::solvers::HQPOutput& sol = solver.solve(form.computeProblemData(b.t, b.q, b.v));
    const auto qp = solver.getQPData();
    if (!b.eq_ready) {
      b.ce_rows = qp.CE.rows();
      b.ci_rows = qp.CI.rows();
      b.eq.reset(qp.H.rows(), b.ce_rows, b.ci_rows);
      b.x_eq.resize(qp.H.rows());
      b.eq_ready = true;
    }
    const auto e0 = Clock::now();
    b.eq.solve_quadprog(qp.H, qp.g, qp.CE, qp.ce0, qp.CI, qp.ci0, b.x_eq);
    const auto e1 = Clock::now();
    b.max_x_diff = std::max(b.max_x_diff, (b.x_eq - sol.x).cwiseAbs().maxCoeff());
    if (out) {
      double* r = out + 3 * i;
      r[0] = us(e1 - e0);
      r[1] = b.eq.getIteratios();
      r[2] = static_cast<double>(b.eq.getActiveSetSize());
    }
  }
}

thread_local std::string g_error;

}  // namespace

extern "C" {

// Last error message of a call that failed (returned null or a negative value).
const char* tsid_tick_error() { return g_error.c_str(); }

void* tsid_tick_create(const char* cfg_path, int with_torso, int with_bounds, int fixed) {
  try {
    auto b = std::make_unique<Bench>();
    b->cfg = read_cfg(cfg_path);
    b->s = build(b->cfg, with_torso != 0, with_bounds != 0);
    b->fixed = fixed != 0;
    b->q = b->cfg.q0;
    b->v = Vec::Zero(b->s.robot->nv());
    b->dv = Vec::Zero(b->s.robot->nv());
    return b.release();
  } catch (const std::exception& e) {
    g_error = e.what();
    return nullptr;
  }
}

int tsid_tick_run(void* h, int n, double* out) {
  try {
    run_block(*static_cast<Bench*>(h), n, out);
    return 0;
  } catch (const std::exception& e) {
    g_error = e.what();
    return -1;
  }
}

int tsid_tick_probe(void* h, int n, double* out) {
  try {
    probe_block(*static_cast<Bench*>(h), n, out);
    return 0;
  } catch (const std::exception& e) {
    g_error = e.what();
    return -1;
  }
}

// info[0..11]: nVar, nEq, nIn, eiquadprog CE rows, CI rows, ticks, failures, max |dv|,
// max |x_standalone - x|, CoM error to its reference (m), base drift from q0 (m), na.
int tsid_tick_info(void* h, double* info) {
  auto& b = *static_cast<Bench*>(h);
  auto& form = *b.s.form;
  info[0] = form.nVar();
  info[1] = form.nEq();
  info[2] = form.nIn();
  info[3] = static_cast<double>(b.ce_rows);
  info[4] = static_cast<double>(b.ci_rows);
  info[5] = static_cast<double>(b.ticks);
  info[6] = static_cast<double>(b.failures);
  info[7] = b.max_dv;
  info[8] = b.max_x_diff;
  info[9] = (b.s.robot->com(form.data()) - b.s.com_ref).norm();
  info[10] = (b.q.head<3>() - b.cfg.q0.head<3>()).norm();
  info[11] = b.s.robot->na();
  return 0;
}

// Torques of the first tick; returns their number (at most cap are written).
int tsid_tick_tau0(void* h, double* out, int cap) {
  auto& b = *static_cast<Bench*>(h);
  const int n = static_cast<int>(b.tau0.size());
  for (int k = 0; k < std::min(n, cap); ++k) out[k] = b.tau0[k];
  return n;
}

void tsid_tick_destroy(void* h) { delete static_cast<Bench*>(h); }

}  // extern "C"
