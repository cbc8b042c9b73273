// Side-by-side timing of Pinocchio's C++ rigid-body algorithms on the real robots,
// for comparison with wbc's Rust implementation.
//
// Usage:
//   bench [--json OUT.json] [--batches N] [--calls N] [--states N] [--extras] [--save-model DIR]
//         --robot NAME URDF FOOT_L FOOT_R HAND_L HAND_R [--robot ...]
//
// Every robot is loaded with a free-flyer root joint. For every algorithm, each
// batch runs `calls` back-to-back calls cycling over a fixed set of random states
// (q from pinocchio::randomConfiguration with finite base bounds, v and a
// uniform in [-1, 1]); one sample = batch time / calls. The algorithms are
// interleaved batch by batch so that machine noise hits them all alike.
// Reported: median and p90 of the per-call samples, in microseconds.

#include <pinocchio/multibody.hpp>
#ifndef BENCH_NO_URDF
  #include <pinocchio/parsers/urdf.hpp>
#endif
#include "model_archive.hpp"
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/compute-all-terms.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <time.h>

#ifndef BENCH_MODE
#define BENCH_MODE "unknown"
#endif

namespace
{

struct RobotSpec
{
  std::string name;
  std::string urdf;
  std::vector<std::string> frames; // left foot, right foot, left hand, right hand
};

struct Stat
{
  std::string algo;
  double median_us;
  double p90_us;
  double min_us;
  double cpu_median_us; // same, from the thread's CPU time (excludes preemption)
};

struct RobotResult
{
  std::string name;
  int nq, nv;
  double mass;
  int nframes;
  std::vector<Stat> stats;
  double checksum;
};

double quantile(std::vector<double> xs, double p)
{
  std::sort(xs.begin(), xs.end());
  // linear interpolation between order statistics
  const double pos = p * double(xs.size() - 1);
  const std::size_t lo = std::size_t(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, xs.size() - 1);
  const double t = pos - double(lo);
  return xs[lo] * (1.0 - t) + xs[hi] * t;
}

std::string loadavg()
{
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  if (!(f >> a >> b >> c))
    return "";
  return a + " " + b + " " + c;
}

double thread_cpu_us()
{
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e6 + double(ts.tv_nsec) * 1e-3;
}

// Keeps the optimizer from discarding results of header-instantiated calls.
volatile double g_sink = 0.0;

RobotResult run_robot(
  const RobotSpec & spec,
  int batches,
  int calls,
  int n_states,
  bool extras,
  const std::string & save_dir)
{
  using namespace pinocchio;
  Model model;
  const std::string ext = ".txt";
  if (
    spec.urdf.size() > ext.size()
    && spec.urdf.compare(spec.urdf.size() - ext.size(), ext.size(), ext) == 0)
  {
    // a model saved with Model::saveToText (see --save-model), free flyer included
    model.loadFromText(spec.urdf);
  }
  else
  {
#ifdef BENCH_NO_URDF
    throw std::runtime_error("built without the URDF parser: pass a .txt model archive");
#else
    pinocchio::urdf::buildModel(spec.urdf, JointModelFreeFlyer(), model);
#endif
  }
  if (!save_dir.empty())
    model.saveToText(save_dir + "/" + spec.name + ".txt");
  Data data(model);

  RobotResult res;
  res.name = spec.name;
  res.nq = model.nq;
  res.nv = model.nv;
  res.mass = computeTotalMass(model);
  res.nframes = model.nframes;

  std::vector<FrameIndex> fids;
  for (const auto & f : spec.frames)
  {
    if (!model.existFrame(f))
      throw std::runtime_error(spec.name + ": frame not found: " + f);
    fids.push_back(model.getFrameId(f));
  }

  // Random states: finite bounds on the free-flyer translation (the URDF
  // parser leaves them infinite), joint limits from the URDF.
  Eigen::VectorXd lo = model.lowerPositionLimit;
  Eigen::VectorXd hi = model.upperPositionLimit;
  for (int i = 0; i < 3; ++i)
  {
    lo[i] = -1.0;
    hi[i] = 1.0;
  }
  for (int i = 0; i < model.nq; ++i)
  {
    if (!std::isfinite(lo[i]) || lo[i] < -1e3)
      lo[i] = -3.14;
    if (!std::isfinite(hi[i]) || hi[i] > 1e3)
      hi[i] = 3.14;
  }
  std::srand(12345); // Eigen's Random and Pinocchio's sampling use std::rand
  std::vector<Eigen::VectorXd> qs, vs, as;
  for (int s = 0; s < n_states; ++s)
  {
    Eigen::VectorXd q(model.nq);
    randomConfiguration(model, lo, hi, q);
    qs.push_back(q);
    vs.push_back(Eigen::VectorXd::Random(model.nv));
    as.push_back(Eigen::VectorXd::Random(model.nv));
  }

  std::vector<Data::Matrix6x> J(4, Data::Matrix6x::Zero(6, model.nv));

  // One entry per algorithm; each runs one call on state s.
  struct Algo
  {
    std::string name;
    std::function<double(int)> call;
  };
  std::vector<Algo> algos = {
    {"rnea",
     [&](int s) { return rnea(model, data, qs[s], vs[s], as[s])[6]; }},
    {"crba",
     [&](int s) { return crba(model, data, qs[s])(6, 6); }},
    {"jacobians4",
     [&](int s) {
       computeJointJacobians(model, data, qs[s]);
       updateFramePlacements(model, data);
       for (int k = 0; k < 4; ++k)
         getFrameJacobian(model, data, fids[k], LOCAL_WORLD_ALIGNED, J[k]);
       return J[0](2, 6) + J[3](0, model.nv - 1);
     }},
    {"com_jacobian",
     [&](int s) {
       // computes data.com[0] and data.Jcom in one pass
       const auto & Jc = jacobianCenterOfMass(model, data, qs[s]);
       return Jc(0, 6) + data.com[0][2];
     }},
    {"all_terms",
     [&](int s) {
       computeAllTerms(model, data, qs[s], vs[s]);
       return data.nle[6] + data.M(6, 6) + data.Jcom(0, 6);
     }},
  };
  if (extras)
  {
    // Not part of the fixed set; to break the figures down.
    // WORLD-convention CRBA (also fills data.Ag and data.J).
    algos.push_back(
      {"crba_world",
       [&](int s) { return crba(model, data, qs[s], Convention::WORLD)(6, 6); }});
    // The pieces of jacobians4.
    algos.push_back(
      {"joint_jacobians",
       [&](int s) { return computeJointJacobians(model, data, qs[s])(2, 6); }});
    algos.push_back(
      {"frame_placements",
       [&](int s) {
         // placements only; kinematics from the last joint-Jacobian call
         (void)s;
         updateFramePlacements(model, data);
         return data.oMf[fids[0]].translation()[2];
       }});
    algos.push_back(
      {"jacobians4_no_fp",
       [&](int s) {
         computeJointJacobians(model, data, qs[s]);
         for (int k = 0; k < 4; ++k)
           getFrameJacobian(model, data, fids[k], LOCAL_WORLD_ALIGNED, J[k]);
         return J[0](2, 6) + J[3](0, model.nv - 1);
       }});
    // Two separate calls: centerOfMass, then jacobianCenterOfMass.
    algos.push_back(
      {"com_then_jacobian",
       [&](int s) {
         const double z = centerOfMass(model, data, qs[s])[2];
         return jacobianCenterOfMass(model, data, qs[s])(0, 6) + z;
       }});
    // Baseline: forward kinematics (placements only).
    algos.push_back(
      {"fk",
       [&](int s) {
         forwardKinematics(model, data, qs[s]);
         return data.oMi[model.njoints - 1].translation()[0];
       }});
  }

  // Warm-up: a few batches of each algorithm.
  double acc = 0.0;
  for (auto & al : algos)
    for (int i = 0; i < 5 * calls; ++i)
      acc += al.call(i % n_states);

  std::vector<std::vector<double>> samples(algos.size()), cpu_samples(algos.size());
  for (std::size_t k = 0; k < algos.size(); ++k)
  {
    samples[k].reserve(batches);
    cpu_samples[k].reserve(batches);
  }
  using clock = std::chrono::steady_clock;
  int s = 0;
  for (int b = 0; b < batches; ++b)
  {
    for (std::size_t k = 0; k < algos.size(); ++k)
    {
      auto & fn = algos[k].call;
      double local = 0.0;
      const double c0 = thread_cpu_us();
      const auto t0 = clock::now();
      for (int i = 0; i < calls; ++i)
      {
        local += fn(s);
        if (++s == n_states)
          s = 0;
      }
      const auto t1 = clock::now();
      const double c1 = thread_cpu_us();
      acc += local;
      cpu_samples[k].push_back((c1 - c0) / calls);
      samples[k].push_back(std::chrono::duration<double, std::micro>(t1 - t0).count() / calls);
    }
  }
  g_sink = acc;
  res.checksum = acc;

  for (std::size_t k = 0; k < algos.size(); ++k)
  {
    Stat st;
    st.algo = algos[k].name;
    st.median_us = quantile(samples[k], 0.5);
    st.p90_us = quantile(samples[k], 0.9);
    st.min_us = *std::min_element(samples[k].begin(), samples[k].end());
    st.cpu_median_us = quantile(cpu_samples[k], 0.5);
    res.stats.push_back(st);
  }
  return res;
}

std::string json_escape(const std::string & s)
{
  std::string o;
  for (char c : s)
  {
    if (c == '"' || c == '\\')
      o += '\\';
    o += c;
  }
  return o;
}

void usage()
{
  std::cerr << "usage: bench [--json OUT] [--batches N] [--calls N] [--states N] [--extras] [--save-model DIR] "
               "--robot NAME URDF FOOT_L FOOT_R HAND_L HAND_R [--robot ...]\n";
}

} // namespace

int main(int argc, char ** argv)
{
  std::string json_path;
  int batches = 300, calls = 1000, n_states = 64;
  bool extras = false;
  std::string save_dir;
  std::vector<RobotSpec> robots;
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    auto need = [&](int n) {
      if (i + n >= argc)
      {
        usage();
        std::exit(2);
      }
    };
    if (a == "--json")
    {
      need(1);
      json_path = argv[++i];
    }
    else if (a == "--batches")
    {
      need(1);
      batches = std::atoi(argv[++i]);
    }
    else if (a == "--calls")
    {
      need(1);
      calls = std::atoi(argv[++i]);
    }
    else if (a == "--states")
    {
      need(1);
      n_states = std::atoi(argv[++i]);
    }
    else if (a == "--save-model")
    {
      need(1);
      save_dir = argv[++i];
    }
    else if (a == "--extras")
      extras = true;
    else if (a == "--robot")
    {
      need(6);
      RobotSpec r;
      r.name = argv[++i];
      r.urdf = argv[++i];
      for (int k = 0; k < 4; ++k)
        r.frames.push_back(argv[++i]);
      robots.push_back(r);
    }
    else
    {
      usage();
      return 2;
    }
  }
  if (robots.empty() || batches < 1 || calls < 1 || n_states < 1)
  {
    usage();
    return 2;
  }

  const std::string load_before = loadavg();
  std::vector<RobotResult> results;
  for (const auto & r : robots)
  {
    RobotResult res = run_robot(r, batches, calls, n_states, extras, save_dir);
    std::fprintf(
      stderr, "# %s: nq=%d nv=%d nframes=%d mass=%.2f kg (checksum %.6g)\n", res.name.c_str(),
      res.nq, res.nv, res.nframes, res.mass, res.checksum);
    for (const auto & st : res.stats)
      std::printf(
        "pinocchio %s %s median_us=%.3f p90_us=%.3f\n", res.name.c_str(), st.algo.c_str(),
        st.median_us, st.p90_us);
    std::fflush(stdout);
    std::fprintf(stderr, "# %s thread-CPU-time medians (us):", res.name.c_str());
    for (const auto & st : res.stats)
      std::fprintf(stderr, " %s=%.3f", st.algo.c_str(), st.cpu_median_us);
    std::fprintf(stderr, "\n");
    results.push_back(res);
  }

  if (!json_path.empty())
  {
    std::ostringstream o;
    o.precision(6);
    o << "{\n";
    o << "  \"library\": \"pinocchio\",\n";
    o << "  \"version\": \"" << PINOCCHIO_MAJOR_VERSION << "." << PINOCCHIO_MINOR_VERSION << "."
      << PINOCCHIO_PATCH_VERSION << "\",\n";
    o << "  \"mode\": \"" << json_escape(BENCH_MODE) << "\",\n";
    o << "  \"compiler\": \"" << json_escape(__VERSION__) << "\",\n";
#ifdef PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION
    o << "  \"template_instantiation\": true,\n";
#else
    o << "  \"template_instantiation\": false,\n";
#endif
    o << "  \"eigen_max_align_bytes\": " << EIGEN_MAX_ALIGN_BYTES << ",\n";
    o << "  \"loadavg_before\": \"" << load_before << "\",\n";
    o << "  \"loadavg_after\": \"" << loadavg() << "\",\n";
    o << "  \"batches\": " << batches << ",\n";
    o << "  \"calls_per_batch\": " << calls << ",\n";
    o << "  \"states\": " << n_states << ",\n";
    o << "  \"unit\": \"us per call\",\n";
    o << "  \"robots\": {\n";
    for (std::size_t r = 0; r < results.size(); ++r)
    {
      const auto & res = results[r];
      o << "    \"" << json_escape(res.name) << "\": {\n";
      o << "      \"nq\": " << res.nq << ", \"nv\": " << res.nv << ", \"nframes\": " << res.nframes
        << ", \"mass_kg\": " << res.mass << ",\n";
      o << "      \"algos\": {\n";
      for (std::size_t k = 0; k < res.stats.size(); ++k)
      {
        const auto & st = res.stats[k];
        o << "        \"" << st.algo << "\": {\"median_us\": " << st.median_us
          << ", \"p90_us\": " << st.p90_us << ", \"min_us\": " << st.min_us
          << ", \"cpu_median_us\": " << st.cpu_median_us << "}"
          << (k + 1 < res.stats.size() ? "," : "") << "\n";
      }
      o << "      }\n";
      o << "    }" << (r + 1 < results.size() ? "," : "") << "\n";
    }
    o << "  }\n}\n";
    std::ofstream f(json_path);
    if (!f)
    {
      std::cerr << "cannot write " << json_path << "\n";
      return 1;
    }
    f << o.str();
  }
  return 0;
}
