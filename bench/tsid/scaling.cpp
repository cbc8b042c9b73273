// TSID 1.10.0 beside the scaling benchmark (docs/benchmarks.md, "How the cost grows"): the
// configurations of examples/scaling/ that TSID can pose, timed in interleaved blocks.
//
//   tsid_scaling ROUNDS BLOCK CFG...
//
// Each CFG is written by `cargo run --release --example scaling -- --tsid-cfg DIR` from a task
// file of examples/scaling/: the URDF, the task file's initial state by joint name, the contacts
// (a 6-D sole: TSID Contact6d on the sole rectangle's four corners; a point: ContactPoint with the
// task file's normal, μ and force bounds), each at its frame's placement in a URDF link (added to
// the Pinocchio model as a frame), and the torso frame. The tasks are those of bench.cpp's
// "torso_bounds" variant (CoM kp 10, torso orientation kp 50, posture kp 5 weight 1e-3, every one
// in TSID's one weighted level, kd = 2√kp; actuation bounds from the URDF), references held at
// the initial state, which is not integrated (a fixed state, as `bench_tsid.sh --fixed`).
// A tick is computeProblemData -> SolverHQuadProgFast::solve -> getActuatorForces. Prints one
// CSV line per configuration: name, contacts, nVar, nEq, nIn, ticks, failures, then medians and
// p99 (µs) of the tick's wall and thread CPU time and the medians of its three parts.

#include <tsid/contacts/contact-6d.hpp>
#include <tsid/contacts/contact-point.hpp>
#include <tsid/formulations/inverse-dynamics-formulation-acc-force.hpp>
#include <tsid/robots/robot-wrapper.hpp>
#include <tsid/solvers/solver-HQP-eiquadprog-fast.hpp>
#include <tsid/tasks/task-actuation-bounds.hpp>
#include <tsid/tasks/task-com-equality.hpp>
#include <tsid/tasks/task-joint-posture.hpp>
#include <tsid/tasks/task-se3-equality.hpp>
#include <tsid/trajectories/trajectory-euclidian.hpp>
#include <tsid/trajectories/trajectory-se3.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

constexpr double kWForceReg = 1e-5, kKpContact = 10.0;
constexpr double kKpCom = 10.0, kKpTorso = 50.0, kKpPosture = 5.0, kWPosture = 1e-3;

using Vec = Eigen::VectorXd;
using Clock = std::chrono::steady_clock;

struct ContactCfg {
  bool six_d = false;
  std::string link;
  pinocchio::SE3 placement;
  double hx = 0, hy = 0;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double mu = 0, fmin = 0, fmax = 0;
};

struct Cfg {
  std::string name, urdf, torso;
  std::vector<double> base;
  std::vector<std::pair<std::string, double>> joints;
  std::vector<ContactCfg> contacts;
};

Cfg read_cfg(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  Cfg c;
  const auto slash = path.find_last_of('/');
  c.name = path.substr(slash == std::string::npos ? 0 : slash + 1);
  c.name = c.name.substr(0, c.name.rfind(".cfg"));
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string key;
    ss >> key;
    if (key == "urdf") ss >> c.urdf;
    else if (key == "torso") ss >> c.torso;
    else if (key == "base") {
      double x;
      while (ss >> x) c.base.push_back(x);
    } else if (key == "joint") {
      std::string n;
      double x;
      ss >> n >> x;
      c.joints.emplace_back(n, x);
    } else if (key == "contact6d" || key == "point") {
      ContactCfg k;
      k.six_d = key == "contact6d";
      ss >> k.link;
      Eigen::Matrix3d r;
      Eigen::Vector3d t;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) ss >> r(i, j);
      for (int i = 0; i < 3; ++i) ss >> t(i);
      k.placement = pinocchio::SE3(r, t);
      if (k.six_d) ss >> k.hx >> k.hy;
      else ss >> k.normal(0) >> k.normal(1) >> k.normal(2);
      ss >> k.mu >> k.fmin >> k.fmax;
      if (!ss) throw std::runtime_error("bad contact line in " + path + ": " + line);
      c.contacts.push_back(k);
    }
  }
  if (c.urdf.empty() || c.base.size() != 7 || c.contacts.empty() || c.torso.empty())
    throw std::runtime_error("incomplete " + path);
  return c;
}

double thread_cpu_us() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e6 + ts.tv_nsec * 1e-3;
}

// Members in construction order: the formulation and the solver go first at destruction.
struct Bench {
  Cfg cfg;
  std::unique_ptr<tsid::robots::RobotWrapper> robot;
  std::vector<std::unique_ptr<tsid::contacts::ContactBase>> contacts;
  std::unique_ptr<tsid::tasks::TaskComEquality> com;
  std::unique_ptr<tsid::tasks::TaskJointPosture> posture;
  std::unique_ptr<tsid::tasks::TaskSE3Equality> torso;
  std::unique_ptr<tsid::tasks::TaskActuationBounds> bounds;
  std::unique_ptr<tsid::InverseDynamicsFormulationAccForce> form;
  std::unique_ptr<tsid::solvers::SolverHQuadProgFast> solver;
  Vec q, v;
  long failures = 0;
  // Per timed tick: wall, CPU, problem data, solve, actuator forces (µs).
  std::vector<double> samples[5];
};

std::unique_ptr<Bench> build(const std::string& path) {
  using namespace tsid;
  auto b = std::make_unique<Bench>();
  b->cfg = read_cfg(path);
  const Cfg& c = b->cfg;
  std::vector<std::string> dirs;
  b->robot = std::make_unique<robots::RobotWrapper>(c.urdf, dirs,
                                                    pinocchio::JointModelFreeFlyer(), false);
  auto& robot = *b->robot;
  auto& model = robot.model();
  // The contact frames, each fixed to its URDF link's frame.
  std::vector<std::string> frames;
  for (size_t i = 0; i < c.contacts.size(); ++i) {
    const auto& k = c.contacts[i];
    const auto link = model.getFrameId(k.link);
    if (link >= model.frames.size()) throw std::runtime_error("no frame " + k.link);
    const auto& lf = model.frames[link];
    const std::string name = "scaling_contact_" + std::to_string(i);
    model.addFrame(pinocchio::Frame(name, lf.parentJoint, link, lf.placement * k.placement,
                                    pinocchio::OP_FRAME));
    frames.push_back(name);
  }
  b->q = Vec::Zero(model.nq);
  b->q.head<7>() = Eigen::Map<const Vec>(c.base.data(), 7);
  for (const auto& [n, x] : c.joints) {
    if (!model.existJointName(n)) throw std::runtime_error("no joint " + n);
    b->q[model.joints[model.getJointId(n)].idx_q()] = x;
  }
  b->v = Vec::Zero(model.nv);
  const int na = robot.na();
  b->form = std::make_unique<InverseDynamicsFormulationAccForce>("tsid", robot, false);
  auto& form = *b->form;
  form.computeProblemData(0.0, b->q, b->v);
  auto& data = form.data();
  for (size_t i = 0; i < c.contacts.size(); ++i) {
    const auto& k = c.contacts[i];
    std::unique_ptr<contacts::ContactBase> ct;
    if (k.six_d) {
      Eigen::Matrix<double, 3, 4> pts;
      pts << -k.hx, -k.hx, k.hx, k.hx,  //
          -k.hy, k.hy, -k.hy, k.hy,      //
          0, 0, 0, 0;
      auto c6 = std::make_unique<contacts::Contact6d>("c" + std::to_string(i), robot, frames[i],
                                                      pts, Eigen::Vector3d::UnitZ(), k.mu,
                                                      k.fmin, k.fmax);
      c6->Kp(kKpContact * Vec::Ones(6));
      c6->Kd(2.0 * std::sqrt(kKpContact) * Vec::Ones(6));
      c6->setReference(robot.framePosition(data, model.getFrameId(frames[i])));
      ct = std::move(c6);
    } else {
      auto cp = std::make_unique<contacts::ContactPoint>("c" + std::to_string(i), robot,
                                                         frames[i], k.normal, k.mu, k.fmin,
                                                         k.fmax);
      cp->Kp(kKpContact * Vec::Ones(3));
      cp->Kd(2.0 * std::sqrt(kKpContact) * Vec::Ones(3));
      cp->setReference(robot.framePosition(data, model.getFrameId(frames[i])));
      cp->useLocalFrame(true);
      ct = std::move(cp);
    }
    form.addRigidContact(*ct, kWForceReg);
    b->contacts.push_back(std::move(ct));
  }
  b->com = std::make_unique<tasks::TaskComEquality>("com", robot);
  b->com->Kp(kKpCom * Vec::Ones(3));
  b->com->Kd(2.0 * std::sqrt(kKpCom) * Vec::Ones(3));
  form.addMotionTask(*b->com, 1.0, 1, 0.0);
  trajectories::TrajectorySample s_com(3);
  s_com.setValue(robot.com(data));
  b->com->setReference(s_com);

  b->posture = std::make_unique<tasks::TaskJointPosture>("posture", robot);
  b->posture->Kp(kKpPosture * Vec::Ones(na));
  b->posture->Kd(2.0 * std::sqrt(kKpPosture) * Vec::Ones(na));
  form.addMotionTask(*b->posture, kWPosture, 1, 0.0);
  trajectories::TrajectorySample s_posture(na);
  s_posture.setValue(b->q.tail(na));
  b->posture->setReference(s_posture);

  b->torso = std::make_unique<tasks::TaskSE3Equality>("torso", robot, c.torso);
  b->torso->Kp(kKpTorso * Vec::Ones(6));
  b->torso->Kd(2.0 * std::sqrt(kKpTorso) * Vec::Ones(6));
  Vec mask(6);
  mask << 0, 0, 0, 1, 1, 1;
  b->torso->setMask(mask);
  form.addMotionTask(*b->torso, 1.0, 1, 0.0);
  trajectories::TrajectorySE3Constant traj("torso", robot.framePosition(data, model.getFrameId(c.torso)));
  trajectories::TrajectorySample s_torso = traj.computeNext();
  b->torso->setReference(s_torso);

  Vec tau_max = model.effortLimit.tail(na);
  b->bounds = std::make_unique<tasks::TaskActuationBounds>("bounds", robot);
  b->bounds->setBounds(-tau_max, tau_max);
  form.addActuationTask(*b->bounds, 1.0, 0, 0.0);
  b->solver = std::make_unique<solvers::SolverHQuadProgFast>("qp");
  b->solver->resize(form.nVar(), form.nEq(), form.nIn());
  return b;
}

void run(Bench& b, int n, bool record) {
  auto us = [](Clock::duration d) { return std::chrono::duration<double, std::micro>(d).count(); };
  for (int i = 0; i < n; ++i) {
    const double cpu0 = thread_cpu_us();
    const auto c0 = Clock::now();
    const auto& hqp = b.form->computeProblemData(0.0, b.q, b.v);
    const auto c1 = Clock::now();
    const auto& sol = b.solver->solve(hqp);
    const auto c2 = Clock::now();
    const Vec& tau = b.form->getActuatorForces(sol);
    const auto c3 = Clock::now();
    const double cpu1 = thread_cpu_us();
    if (sol.status != tsid::solvers::HQP_STATUS_OPTIMAL || !tau.allFinite()) ++b.failures;
    if (record) {
      const double r[5] = {us(c3 - c0), cpu1 - cpu0, us(c1 - c0), us(c2 - c1), us(c3 - c2)};
      for (int k = 0; k < 5; ++k) b.samples[k].push_back(r[k]);
    }
  }
}

double quantile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(std::lround((v.size() - 1) * p))];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s ROUNDS BLOCK CFG...\n", argv[0]);
    return 2;
  }
  const int rounds = std::atoi(argv[1]), block = std::atoi(argv[2]);
  try {
    std::vector<std::unique_ptr<Bench>> benches;
    for (int i = 3; i < argc; ++i) benches.push_back(build(argv[i]));
    for (auto& b : benches) run(*b, 200, false);
    const size_t k = benches.size();
    for (int r = 0; r < rounds; ++r)
      for (size_t i = 0; i < k; ++i) run(*benches[(i + r) % k], block, true);
    std::printf(
        "file,contacts,nv,variables,eq,ineq,ticks,failures,wall_median_us,wall_p99_us,"
        "cpu_median_us,cpu_p99_us,problem_data_us,solve_us,actuator_forces_us\n");
    for (auto& b : benches) {
      const auto& s = b->samples;
      std::printf("%s,%zu,%d,%u,%u,%u,%zu,%ld,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f\n",
                  b->cfg.name.c_str(), b->cfg.contacts.size(), b->robot->nv(), b->form->nVar(),
                  b->form->nEq(), b->form->nIn(), s[0].size(), b->failures, quantile(s[0], 0.5),
                  quantile(s[0], 0.99), quantile(s[1], 0.5), quantile(s[1], 0.99),
                  quantile(s[2], 0.5), quantile(s[3], 0.5), quantile(s[4], 0.5));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tsid_scaling: %s\n", e.what());
    return 1;
  }
  return 0;
}
