// The shape of a ros2_control controller on the wbc C API: compile a task file once (on_init /
// on_configure), resolve handles by name, then per update(): write the measured state, set the
// references, step, send the torques. Here the robot stands still at the compiler's initial state
// while its CoM reference sways; half-way the CoM gains and the posture weight are retuned and a
// recompiled program of the same structure is swapped in, all between two ticks.
//
//   control_loop TASK_FILE [TICKS]      exit 0 when every check passes
//
// Checks: every tick succeeds, torques are finite, the contact normal forces carry the robot's
// weight, and (wbc_allocations, the library's counting allocator) the loop allocates nothing.

#include "wbc.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace {

int fail(const char *what, const char *msg) {
  std::fprintf(stderr, "control_loop: %s\n%s\n", what, msg);
  return 1;
}

}  // namespace

int main(int argc, char **argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: control_loop TASK_FILE [TICKS]\n");
    return 2;
  }
  const int ticks = argc > 2 ? std::atoi(argv[2]) : 1000;
  std::vector<char> msg(16384);

  // --- configure: compile, instantiate, resolve handles (allocates, once) ---
  WbcProgram *program = nullptr;
  if (wbc_program_compile(argv[1], &program, msg.data(), msg.size()) != WBC_STATUS_OK)
    return fail("the task file does not compile", msg.data());
  WbcProgram *retuned = nullptr;  // the same file recompiled, as after an edit
  if (wbc_program_compile(argv[1], &retuned, msg.data(), msg.size()) != WBC_STATUS_OK)
    return fail("the task file does not compile", msg.data());
  WbcController *ctl = nullptr;
  if (wbc_controller_new(program, &ctl, msg.data(), msg.size()) != WBC_STATUS_OK)
    return fail("the program cannot be instantiated", msg.data());
  const WbcDims d = wbc_dims(ctl);
  std::vector<double> q(d.nq), v(d.nv, 0.0), tau(d.nj), forces(d.nforces);
  wbc_program_initial_state(program, q.data(), q.size());
  const int com = wbc_task(ctl, "com");
  const int posture = wbc_task(ctl, "posture");
  if (com < 0 || posture < 0) return fail("no `com` or `posture` task", "");
  size_t com_len = 0, com_dim = 0, posture_dim = 0;
  wbc_task_sizes(ctl, com, &com_len, &com_dim);
  wbc_task_sizes(ctl, posture, nullptr, &posture_dim);
  std::vector<double> posture_weight(posture_dim, 1e-2);

  // A first tick captures the references the task file leaves open (the CoM at rest).
  WbcTickInfo info;
  if (wbc_step(ctl, q.data(), q.size(), v.data(), v.size(), &info) != WBC_STATUS_OK)
    return fail("first tick failed", wbc_last_error(ctl));
  wbc_copy_forces(ctl, forces.data(), forces.size());
  double weight = 0.0;  // Σ f_z over the contacts: 6 variables (f, τ) per wrench-cone sole
  for (size_t i = 2; i < forces.size(); i += 6) weight += forces[i];

  double c0[3];
  if (wbc_get_reference(ctl, com, c0, 3) != WBC_STATUS_OK) return fail("CoM reference", "");

  // --- update() loop: nothing below allocates ---
  double ref[3], vel[3], acc[3];
  const double kp[3] = {40.0, 40.0, 40.0}, kd[3] = {12.65, 12.65, 12.65};
  const unsigned long long before = wbc_allocations();
  int failed = 0, status = 0;
  double worst_force = 0.0, max_tau = 0.0;
  for (int i = 0; i < ticks; ++i) {
    const double t = i * 1e-3, w = 3.14159265358979323846, s = std::sin(w * t), c = std::cos(w * t);
    ref[0] = c0[0];
    ref[1] = c0[1] + 0.02 * s;
    ref[2] = c0[2];
    vel[0] = 0.0, vel[1] = 0.02 * w * c, vel[2] = 0.0;
    acc[0] = 0.0, acc[1] = -0.02 * w * w * s, acc[2] = 0.0;
    status |= wbc_set_reference(ctl, com, ref, 3, vel, acc, 3) == WBC_STATUS_OK ? 0 : 1;
    if (i == ticks / 2) {
      // A swap restores the file's values, so it comes first; then the live retuning.
      status |= wbc_swap_program(ctl, retuned);
      status |= wbc_set_task_gains(ctl, com, kp, kd, 3);
      status |= wbc_set_task_weight(ctl, posture, posture_weight.data(), posture_dim);
    }
    if (wbc_step(ctl, q.data(), q.size(), v.data(), v.size(), &info) != WBC_STATUS_OK) {
      ++failed;
      continue;
    }
    wbc_copy_tau(ctl, tau.data(), tau.size());  // ... send to the hardware interface
    wbc_copy_forces(ctl, forces.data(), forces.size());
    double fz = 0.0;
    for (size_t k = 2; k < forces.size(); k += 6) fz += forces[k];
    worst_force = std::fmax(worst_force, std::fabs(fz - weight) / weight);
    for (double x : tau) {
      if (!std::isfinite(x)) ++failed;
      max_tau = std::fmax(max_tau, std::fabs(x));
    }
  }
  const unsigned long long allocs = wbc_allocations() - before;
  std::printf(
      "control_loop: %d ticks, %d failed, setter errors %d, max |tau| %.1f N m, "
      "normal forces within %.2f%% of the first tick's %.1f N, %llu allocations in the loop\n",
      ticks, failed, status, max_tau, 100.0 * worst_force, weight, allocs);

  // Bad input is an error, not a crash: a wrong-length state, a NaN state.
  const WbcStatus short_q = wbc_step(ctl, q.data(), q.size() - 1, v.data(), v.size(), &info);
  std::vector<double> nan_q(q);
  nan_q[8] = NAN;
  const WbcStatus nan_state = wbc_step(ctl, nan_q.data(), nan_q.size(), v.data(), v.size(), &info);
  wbc_copy_tau(ctl, tau.data(), tau.size());
  bool zero = true;
  for (double x : tau) zero = zero && x == 0.0;
  std::printf("control_loop: NaN state -> status %d (%s), zero torques %s\n", static_cast<int>(nan_state),
              wbc_last_error(ctl), zero ? "yes" : "no");

  wbc_controller_free(ctl);
  wbc_program_free(program);
  wbc_program_free(retuned);
  const bool ok = failed == 0 && status == 0 && allocs == 0 && worst_force < 0.05 &&
                  short_q == WBC_STATUS_STEP && nan_state == WBC_STATUS_STEP && zero;
  std::printf("control_loop: %s\n", ok ? "ok" : "FAILED");
  return ok ? 0 : 1;
}
