/* One planning query of a chapter-4 forward model, compiled (codegen.py): Algorithm 1 in C.
 *
 * The twin of `ForwardModelPlanner.plan` with method "secant" (search.py), operation for
 * operation: the RK4 rollout of the current step (line 1), then `secant_search` on
 * r(θ⁺) = rollout_end(touchdown(x_end, θ⁺, p)).θ̇ − θ̇_des from θ⁺ = 0 and θ⁺ = −α sign(θ̇_end),
 * then the switch (4.7) and the placement at the returned θ⁺. A change to either is made in both;
 * tests/unit/planning/forward_model/test_forward_model_native.py proves they agree.
 *
 * The model comes from casadi's code generator (codegen.py writes fm_model.c / .h for the build):
 * fm_reference(x0, p, T) -> c, fm_step(x, k, c, T) -> x after RK4 substep k of T / FM_NSTEPS,
 * fm_touchdown(x, θ⁺, p) -> (x⁺, p⁺), fm_placement(x, θ⁺, p) -> Δu; FM_NX, FM_NC and FM_NSTEPS
 * are given on the command line. Compiled without floating-point contraction: the same
 * IEEE operations as casadi's virtual machine, so the same bits.
 */
#include <math.h>

#include "fm_model.h"

#define FM_NQ (FM_NX / 2)
#define FM_SZ_W 64 /* >= every generated function's work size (checked below) */
#define FM_SZ_IW 8

#if fm_reference_SZ_W > FM_SZ_W || fm_step_SZ_W > FM_SZ_W || fm_touchdown_SZ_W > FM_SZ_W || \
    fm_placement_SZ_W > FM_SZ_W
#error "a generated function needs more work memory than FM_SZ_W"
#endif
#if fm_reference_SZ_IW > FM_SZ_IW || fm_step_SZ_IW > FM_SZ_IW || \
    fm_touchdown_SZ_IW > FM_SZ_IW || fm_placement_SZ_IW > FM_SZ_IW
#error "a generated function needs more integer work memory than FM_SZ_IW"
#endif
#if fm_step_SZ_ARG > 8 || fm_reference_SZ_ARG > 8 || fm_touchdown_SZ_ARG > 8 || \
    fm_placement_SZ_ARG > 8 || fm_touchdown_SZ_RES > 8
#error "a generated function takes more arguments than Work holds"
#endif

/* Query input layout (doubles). */
enum {
  IN_X = 0,                     /* model state (FM_NX,) */
  IN_P = FM_NX,                 /* model parameter of the current step */
  IN_T_REMAINING,               /* [s] */
  IN_T_NEXT,                    /* [s] */
  IN_RATE_DESIRED,              /* [rad/s] */
  IN_MAX_ITERATIONS,            /* N (an integer value) */
  IN_TOLERANCE,                 /* ε [rad/s] */
  IN_SECANT_STEP,               /* α [rad] */
  IN_MAX_ANGLE,                 /* [rad] */
  IN_SIZE
};

/* Query output layout (doubles), after the states. */
enum {
  OUT_THETA = 0, /* θ⁺ [rad] */
  OUT_RESIDUAL,  /* r(θ⁺) [rad/s] */
  OUT_ITERATIONS,
  OUT_EVALUATIONS,
  OUT_PLACEMENT, /* Δu [m] */
  OUT_X_PLUS,    /* (FM_NX,) the state after the switch */
  OUT_SIZE = OUT_X_PLUS + FM_NX
};

typedef struct {
  const casadi_real* arg[8];
  casadi_real* res[8];
  casadi_int iw[FM_SZ_IW];
  casadi_real w[FM_SZ_W];
} Work;

/* RK4 over one step of duration T from x (FM_NX,): states (FM_NSTEPS + 1, FM_NX) row major, or
 * only the end state in `end` when states is NULL (build_rollouts' rollout / rollout_end). */
static void rollout(Work* wk, const double* x0, double p, double T, double* states, double* end) {
  double c[FM_NC], x[FM_NX], next[FM_NX], k_real;
  wk->arg[0] = x0, wk->arg[1] = &p, wk->arg[2] = &T, wk->res[0] = c;
  fm_reference(wk->arg, wk->res, wk->iw, wk->w, 0);
  for (int i = 0; i < FM_NX; ++i) x[i] = x0[i];
  if (states)
    for (int i = 0; i < FM_NX; ++i) states[i] = x0[i];
  wk->arg[0] = x, wk->arg[1] = &k_real, wk->arg[2] = c, wk->arg[3] = &T, wk->res[0] = next;
  for (int k = 0; k < FM_NSTEPS; ++k) {
    k_real = (double)k;
    fm_step(wk->arg, wk->res, wk->iw, wk->w, 0);
    for (int i = 0; i < FM_NX; ++i) x[i] = next[i];
    if (states)
      for (int i = 0; i < FM_NX; ++i) states[(k + 1) * FM_NX + i] = x[i];
  }
  if (end)
    for (int i = 0; i < FM_NX; ++i) end[i] = x[i];
}

static void touchdown(Work* wk, const double* x_end, double theta, double p, double* x_plus,
                      double* p_plus) {
  wk->arg[0] = x_end, wk->arg[1] = &theta, wk->arg[2] = &p;
  wk->res[0] = x_plus, wk->res[1] = p_plus;
  fm_touchdown(wk->arg, wk->res, wk->iw, wk->w, 0);
}

/* r(θ⁺) of search.py's `ForwardModelPlanner._touchdown_angle.residual`. */
static double residual(Work* wk, const double* x_end, double theta, double p, double t_next,
                       double rate_desired) {
  double x0[FM_NX], p_next, end[FM_NX];
  touchdown(wk, x_end, theta, p, x0, &p_next);
  rollout(wk, x0, p_next, t_next, 0, end);
  return end[FM_NQ] - rate_desired;
}

static double clip(double v, double bound) { return v < -bound ? -bound : (v > bound ? bound : v); }

/* search.py's `secant_search` on `residual` (see it for the lines of Algorithm 1). */
static void secant(Work* wk, const double* in, const double* x_end, double theta0, double theta1,
                   double* out) {
  const double p = in[IN_P], t_next = in[IN_T_NEXT], des = in[IN_RATE_DESIRED];
  const int max_iterations = (int)in[IN_MAX_ITERATIONS];
  const double tolerance = in[IN_TOLERANCE], max_angle = in[IN_MAX_ANGLE];
  double r0 = residual(wk, x_end, theta0, p, t_next, des), r1;
  int evaluations = 1, n;
  double best_abs = isfinite(r0) ? fabs(r0) : INFINITY, best_theta = theta0, best_r = r0;
  for (n = 1; n <= max_iterations; ++n) {
    r1 = residual(wk, x_end, theta1, p, t_next, des);
    evaluations += 1;
    if (isfinite(r1) && fabs(r1) < best_abs) best_abs = fabs(r1), best_theta = theta1, best_r = r1;
    if (!isfinite(r1)) break;
    if (fabs(r1) < tolerance || n == max_iterations) {
      out[OUT_THETA] = theta1, out[OUT_RESIDUAL] = r1;
      out[OUT_ITERATIONS] = n, out[OUT_EVALUATIONS] = evaluations;
      return;
    }
    if (r1 == r0 || !isfinite(r0)) break;
    const double theta2 = theta1 - r1 * (theta1 - theta0) / (r1 - r0); /* lines 12-13 */
    theta0 = theta1, r0 = r1, theta1 = clip(theta2, max_angle);
  }
  out[OUT_THETA] = best_theta, out[OUT_RESIDUAL] = best_r;
  out[OUT_ITERATIONS] = n, out[OUT_EVALUATIONS] = evaluations;
}

/* One query: in (IN_SIZE,), states (FM_NSTEPS + 1, FM_NX) of the current step, out (OUT_SIZE,).
 * Returns 0, or 1 when the current step's end state is not finite (nothing else written). */
__attribute__((visibility("default"))) int fm_query(const double* in, double* states,
                                                    double* out) {
  Work wk;
  double p_plus;
  rollout(&wk, in + IN_X, in[IN_P], in[IN_T_REMAINING], states, 0); /* Algorithm 1, line 1 */
  const double* x_end = states + FM_NSTEPS * FM_NX;
  for (int i = 0; i < FM_NX; ++i)
    if (!isfinite(x_end[i])) return 1;
  const double direction = x_end[FM_NQ] >= 0.0 ? 1.0 : -1.0;
  secant(&wk, in, x_end, 0.0, -direction * in[IN_SECANT_STEP], out);
  const double theta = out[OUT_THETA];
  touchdown(&wk, x_end, theta, in[IN_P], out + OUT_X_PLUS, &p_plus);
  wk.arg[0] = x_end, wk.arg[1] = &theta, wk.arg[2] = in + IN_P, wk.res[0] = out + OUT_PLACEMENT;
  fm_placement(wk.arg, wk.res, wk.iw, wk.w, 0);
  return 0;
}

/* The layout this library was built for: FM_NX, FM_NSTEPS, IN_SIZE, OUT_SIZE. */
__attribute__((visibility("default"))) void fm_sizes(long* sizes) {
  sizes[0] = FM_NX, sizes[1] = FM_NSTEPS, sizes[2] = IN_SIZE, sizes[3] = OUT_SIZE;
}
