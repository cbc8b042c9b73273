/* wbc C API. Generated from capi/src by cbindgen (capi/tests/header.rs): do not edit. */

#ifndef WBC_H
#define WBC_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

// What a call did.
typedef enum WbcStatus {
  // Success.
  WBC_STATUS_OK = 0,
  // A null pointer, a wrong length, a non-finite value, bounds out of order or an unknown
  // handle index; nothing was changed.
  WBC_STATUS_INVALID_ARGUMENT = 1,
  // The task file has errors (all of them are in the message).
  WBC_STATUS_COMPILE = 2,
  // The file could not be read, or the program cannot be instantiated.
  WBC_STATUS_LOAD = 3,
  // The tick failed: the command holds the safe command (send it); the reason is in
  // [`wbc_last_error`].
  WBC_STATUS_STEP = 4,
  // The program's structure differs from the running one's; nothing was changed.
  WBC_STATUS_SWAP = 5,
  // The program has no such term (e.g. joint limits switched off).
  WBC_STATUS_NOT_IN_PROGRAM = 6,
  // A bug inside the library (caught before it reached the caller).
  WBC_STATUS_PANIC = 7,
} WbcStatus;

// A controller with its command buffer (opaque).
typedef struct WbcController WbcController;

// A compiled program (opaque).
typedef struct WbcProgram WbcProgram;

// Sizes of a controller's vectors.
typedef struct WbcDims {
  // Length of `q` (7 base coordinates `[x y z qx qy qz qw]` + joints on a floating base).
  size_t nq;
  // Length of `v` (6 base + joints on a floating base) and of `vdot`.
  size_t nv;
  // Controlled joints: length of `tau` and of the servo targets.
  size_t nj;
  // Contact force variables (all contacts, in program order).
  size_t nforces;
  // Tasks, contacts: valid handle indices are `0..ntasks`, `0..ncontacts`.
  size_t ntasks;
  // Number of contacts.
  size_t ncontacts;
} WbcDims;

// Statistics of the last tick.
typedef struct WbcTickInfo {
  // QP iterations summed over levels.
  uint64_t iterations;
  // Levels solved.
  uint64_t levels;
  // Largest violation of a hard constraint by the solution.
  double worst_violation;
  // Time in the dynamics update (s).
  double dynamics_time;
  // Time assembling the QPs (s).
  double assembly_time;
  // Time in the QP backends (s).
  double solve_time;
  // Whether the command is the safe command.
  bool safe;
} WbcTickInfo;

#ifdef __cplusplus
extern "C" {
#endif // __cplusplus

// Compiles and checks the task file at `path` (TOML; the URDF path inside is relative to it),
// exactly as `wbc-compile` does (compile, then a dry first tick). On success `*out` is a new
// program (free it with [`wbc_program_free`]); on [`WbcStatus::Compile`] the message buffer
// `(msg, msg_len)` holds every error, each as `file:line:col: error[CODE]: …` with its hint
// (truncated to the buffer, NUL-terminated; `msg` may be null).
enum WbcStatus wbc_program_compile(const char *path,
                                   struct WbcProgram **out,
                                   char *msg,
                                   size_t msg_len);

// Loads a `program.json` written by `wbc-compile -o`. Like [`wbc_program_compile`];
// [`WbcStatus::Load`] when the file cannot be read or parsed.
enum WbcStatus wbc_program_load(const char *path,
                                struct WbcProgram **out,
                                char *msg,
                                size_t msg_len);

// Copies the program's initial state into `q` (`nq` values): for a compiled task file the
// configuration the compiler's dry first tick ran at (the spec's posture reference, base
// placed with the active soles flat on `z = 0`), for a loaded `program.json` the neutral one.
enum WbcStatus wbc_program_initial_state(const struct WbcProgram *program, double *q, size_t nq);

// Frees a program (null is ignored). Controllers made from it stay valid.
void wbc_program_free(struct WbcProgram *program);

// Instantiates a controller from `program` (allocates every buffer, once). On
// [`WbcStatus::Load`] the message buffer says why.
enum WbcStatus wbc_controller_new(const struct WbcProgram *program,
                                  struct WbcController **out,
                                  char *msg,
                                  size_t msg_len);

// Frees a controller (null is ignored).
void wbc_controller_free(struct WbcController *ctl);

// The sizes of a controller's vectors (zeros for a null controller).
struct WbcDims wbc_dims(const struct WbcController *ctl);

// The message of the controller's last failed call (NUL-terminated, valid until the next
// call on it; empty after a success). Never null for a non-null controller.
const char *wbc_last_error(const struct WbcController *ctl);

// The handle (index) of the task named `name`, or −1.
int32_t wbc_task(const struct WbcController *ctl, const char *name);

// The handle (index) of the contact named `name`, or −1.
int32_t wbc_contact(const struct WbcController *ctl, const char *name);

// The handle (index in `tau`) of the controlled joint named `name` (URDF name), or −1.
int32_t wbc_joint(const struct WbcController *ctl, const char *name);

// The length of a task's reference ([`wbc_set_reference`]) and of its velocity,
// acceleration, weights and gains, or 0 for a bad handle.
enum WbcStatus wbc_task_sizes(const struct WbcController *ctl,
                              int32_t task,
                              size_t *reference_len,
                              size_t *dim);

// Sets a task's reference from the next tick on: `target` (`target_len` values, laid out by
// the task's kind: `[x y z]` for com, position and angular momentum tasks, a quaternion
// `[x y z w]` for orientation tasks, `[x y z qx qy qz qw]` for frame and relative pose tasks,
// one value per joint for posture tasks), velocity and feedforward acceleration (`dim`
// values each; null for zeros). Sizes: [`wbc_task_sizes`].
enum WbcStatus wbc_set_reference(struct WbcController *ctl,
                                 int32_t task,
                                 const double *target,
                                 size_t target_len,
                                 const double *vel,
                                 const double *acc,
                                 size_t dim);

// Copies a task's current position reference into `out` (`len` = its reference length, laid
// out as [`wbc_set_reference`] takes it): the one set last, or the value captured at the first
// tick.
enum WbcStatus wbc_get_reference(struct WbcController *ctl, int32_t task, double *out, size_t len);

// Activates (`active` true) or releases a contact from the next tick on.
enum WbcStatus wbc_set_contact_active(struct WbcController *ctl, int32_t contact, bool active);

// Sets a contact's normal-force bounds (N, `0 ≤ fmin ≤ fmax`, `fmax` may be `INFINITY`).
enum WbcStatus wbc_set_contact_force_bounds(struct WbcController *ctl,
                                            int32_t contact,
                                            double fmin,
                                            double fmax);

// Sets a contact's friction coefficient (> 0).
enum WbcStatus wbc_set_contact_friction(struct WbcController *ctl, int32_t contact, double mu);

// Sets a joint's torque bounds (N m, `lower ≤ upper`).
enum WbcStatus wbc_set_torque_limits(struct WbcController *ctl,
                                     int32_t joint,
                                     double lower,
                                     double upper);

// Sets a joint's position limits (`lower ≤ upper`); [`WbcStatus::NotInProgram`] when the
// program does not enforce position limits.
enum WbcStatus wbc_set_joint_position_limits(struct WbcController *ctl,
                                             int32_t joint,
                                             double lower,
                                             double upper);

// Sets a joint's velocity limit (> 0); [`WbcStatus::NotInProgram`] when the program does not
// enforce velocity limits.
enum WbcStatus wbc_set_joint_velocity_limit(struct WbcController *ctl, int32_t joint, double v_max);

// Sets a joint's friction compensation (Coulomb N m, viscous N m s/rad, ≥ 0);
// [`WbcStatus::NotInProgram`] without a `[compensation]` section.
enum WbcStatus wbc_set_joint_friction(struct WbcController *ctl,
                                      int32_t joint,
                                      double coulomb,
                                      double viscous);

// Sets a task's per-row weights (`dim` values ≥ 0).
enum WbcStatus wbc_set_task_weight(struct WbcController *ctl,
                                   int32_t task,
                                   const double *weight,
                                   size_t dim);

// Sets a task's PD gains (`dim` values each, ≥ 0).
enum WbcStatus wbc_set_task_gains(struct WbcController *ctl,
                                  int32_t task,
                                  const double *kp,
                                  const double *kd,
                                  size_t dim);

// Swaps in a recompiled program of the same structure between two ticks, without allocating
// (see `Controller::swap_program`); [`WbcStatus::Swap`] with the reason in
// [`wbc_last_error`] when its structure differs (nothing changed then).
enum WbcStatus wbc_swap_program(struct WbcController *ctl, const struct WbcProgram *program);

// Runs one control tick at state `q` (`nq` values: base `[x y z qx qy qz qw]`, then joints)
// and `v` (`nv` values: base linear and angular velocity in the base frame, then joint rates).
// Allocates nothing. On [`WbcStatus::Ok`] or [`WbcStatus::Step`] the controller's command
// ([`wbc_tau`], …) holds the torques to send — the safe command on `Step`; on a wrong length
// or a non-finite state it holds zero torques and the status is `Step` too. `info` may be
// null.
enum WbcStatus wbc_step(struct WbcController *ctl,
                        const double *q,
                        size_t nq,
                        const double *v,
                        size_t nv,
                        struct WbcTickInfo *info);

// The joint torques of the last tick (`nj` values, valid until the next step or free).
const double *wbc_tau(const struct WbcController *ctl);

// Copies the joint torques of the last tick into `out` (`nj` values).
enum WbcStatus wbc_copy_tau(const struct WbcController *ctl, double *out, size_t nj);

// Copies the accelerations `v̇` of the last tick into `out` (`nv` values; zeros on a safe
// command).
enum WbcStatus wbc_copy_vdot(const struct WbcController *ctl, double *out, size_t nv);

// Copies the contact force variables of the last tick into `out` (`nforces` values, contact
// after contact, each in its normal frame).
enum WbcStatus wbc_copy_forces(const struct WbcController *ctl, double *out, size_t nforces);

// Joint position and velocity targets for joint PD servos from the last command at state
// `(q, v)` (`nj` values each; see `Controller::servo_targets`).
enum WbcStatus wbc_servo_targets(struct WbcController *ctl,
                                 const double *q,
                                 size_t nq,
                                 const double *v,
                                 size_t nv,
                                 double *q_d,
                                 double *v_d,
                                 size_t nj);

// Allocations made so far by the calling thread inside this library (a counting allocator
// wraps the system one): read it around a control loop to check that it allocates nothing.
uint64_t wbc_allocations(void);

#ifdef __cplusplus
}  // extern "C"
#endif  // __cplusplus

#endif  /* WBC_H */
