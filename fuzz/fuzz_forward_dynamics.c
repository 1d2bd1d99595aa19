/* fuzz_forward_dynamics.c: libFuzzer harness of <robot>_forward_dynamics.
 *
 * Mode byte % 2:
 *   0  physical inputs from words: q over the joint limits widened by 25%, qd in
 *      [-FUZZ_QD_MAX, FUZZ_QD_MAX], tau in [-2, 2] times the actuator torque limits;
 *   1  q, qd, tau raw: 18 reals bit for bit (NaN, inf, huge, subnormal, -0.0).
 * Asserted on every input (the header comment's contract):
 *   the status is one the header documents (OK, E_NOT_POSITIVE_DEFINITE, E_INVALID_ARGUMENT,
 *   E_OVERFLOW); a failure status comes with qdd all zero; OK comes with a finite qdd; an
 *   input with a NaN or infinite entry gives E_INVALID_ARGUMENT; finite inputs of moderate
 *   size (|x| <= REAL_MAX^(1/4), so that the quadratic velocity terms cannot overflow) never
 *   give E_OVERFLOW.
 * Asserted in mode 0: the status is OK (the nominal mass matrix is positive definite at
 *   every finite q; the header reserves E_NOT_POSITIVE_DEFINITE for bad parameters).
 * Asserted for OK with inputs of physical size (|q| <= 100, |qd| <= 1e3, |tau| <= 1e6; beyond,
 *   the two models' different roundings of angle sums and of velocity products that cancel
 *   dominate the comparison): qdd solves the dynamics,
 *   max |inverse_dynamics(q, qd, qdd) - tau| <= FUZZ_FD_RTOL * scale,
 *   scale = max(||tau||, ||inverse_dynamics(q, qd, 0)||, ||A(q)|| ||qdd||) (infinity norms),
 * a backward error: the LDL^T solve of the symmetric positive definite A is backward stable,
 * and forward and inverse dynamics round their ~1000 operations differently;
 * double 1e-12 (4500 eps), float 1e-4 (840 eps).
 */
#include "fuzz_common.h"

#ifndef FUZZ_FD_RTOL
#if FZ_IS_FLOAT
#define FUZZ_FD_RTOL 1e-4
#else
#define FUZZ_FD_RTOL 1e-12
#endif
#endif

#ifndef FUZZ_QD_MAX
#define FUZZ_QD_MAX 10.0
#endif

static double worst_residual;

static double norm_inf(const fz_real *x, int n)
{
    double best = 0.0;
    int i;
    for (i = 0; i < n; ++i) {
        const double a = fabs((double)x[i]);
        if (!(a <= best)) {
            best = a;
        }
    }
    return best;
}

static double matrix_norm_inf(const fz_real *A, int n)
{
    double best = 0.0;
    int i, j;
    for (i = 0; i < n; ++i) {
        double sum = 0.0;
        for (j = 0; j < n; ++j) {
            sum += fabs((double)A[n * i + j]);
        }
        if (!(sum <= best)) {
            best = sum;
        }
    }
    return best;
}

static void check(const fz_real q[FZ_NQ], const fz_real qd[FZ_NQ], const fz_real tau[FZ_NQ], int physical)
{
    static const int documented[] = FUZZ_STATUS_FORWARD_DYNAMICS;
    const int n_documented = (int)(sizeof documented / sizeof documented[0]);
    fz_real qdd[FZ_NQ], zero[FZ_NQ], tau2[FZ_NQ], n[FZ_NQ], A[FZ_NQ * FZ_NQ];
    double err = 0.0, scale, bound;
    int status, i;
    const int finite = fz_all_finite(q, FZ_NQ) && fz_all_finite(qd, FZ_NQ) && fz_all_finite(tau, FZ_NQ);
    const int moderate = fz_all_moderate(q, FZ_NQ) && fz_all_moderate(qd, FZ_NQ) && fz_all_moderate(tau, FZ_NQ);
    const int sized = fz_all_within(q, FZ_NQ, FZ_PHYSICAL_Q) && fz_all_within(qd, FZ_NQ, FZ_PHYSICAL_QD)
        && fz_all_within(tau, FZ_NQ, FZ_PHYSICAL_TAU);
    for (i = 0; i < FZ_NQ; ++i) {
        qdd[i] = (fz_real)NAN; /* an output left unwritten shows as NaN */
        zero[i] = (fz_real)0;
    }
    fz_set_input(0, "q", q, FZ_NQ);
    fz_set_input(1, "qd", qd, FZ_NQ);
    fz_set_input(2, "tau", tau, FZ_NQ);
    status = FZ_FN(forward_dynamics)(q, qd, tau, qdd);
    if (!fz_status_in(status, documented, n_documented)) {
        fz_fail("forward_dynamics", "undocumented status", status, 0);
    }
    if (finite != (status != FZ_CODE(E_INVALID_ARGUMENT))) {
        fz_fail("forward_dynamics", "E_INVALID_ARGUMENT if and only if an input is not finite", status, finite);
    }
    if (moderate && status == FZ_CODE(E_OVERFLOW)) {
        fz_fail("forward_dynamics", "E_OVERFLOW for moderate finite inputs", status, 0);
    }
    if (physical && status != FZ_CODE(OK)) {
        fz_fail("forward_dynamics", "failure status for physical inputs with the nominal model", status, 0);
    }
    if (status != FZ_CODE(OK)) {
        if (!fz_all_zero(qdd, FZ_NQ)) {
            fz_fail("forward_dynamics", "failure status with qdd not zero", status, 0);
        }
        return;
    }
    if (!fz_all_finite(qdd, FZ_NQ)) {
        fz_fail("forward_dynamics", "OK with a non-finite qdd", status, 0);
    }
    if (!moderate) {
        return;
    }
    if (!sized) {
        return;
    }
    FZ_FN(inverse_dynamics)(q, qd, qdd, tau2);
    FZ_FN(inverse_dynamics)(q, qd, zero, n);
    FZ_FN(mass_matrix)(q, A);
    for (i = 0; i < FZ_NQ; ++i) {
        const double d = fabs((double)tau2[i] - (double)tau[i]);
        if (!(d <= err)) {
            err = d;
        }
    }
    scale = norm_inf(tau, FZ_NQ);
    if (norm_inf(n, FZ_NQ) > scale) {
        scale = norm_inf(n, FZ_NQ);
    }
    if (matrix_norm_inf(A, FZ_NQ) * norm_inf(qdd, FZ_NQ) > scale) {
        scale = matrix_norm_inf(A, FZ_NQ) * norm_inf(qdd, FZ_NQ);
    }
    bound = FUZZ_FD_RTOL * scale;
    if (bound < DBL_MIN) {
        bound = DBL_MIN; /* all-zero scale: an exact zero residual is still required */
    }
    fz_margin("forward_dynamics_residual", err / bound, &worst_residual);
    if (!(err <= bound)) {
        fz_fail("forward_dynamics", "OK but max |ID(q, qd, qdd) - tau| above FUZZ_FD_RTOL * scale", err, bound);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz_stream s = fz_open(data, size);
    fz_real q[FZ_NQ], qd[FZ_NQ], tau[FZ_NQ];
    int i;
    const int mode = fz_byte(&s) % 2;
    for (i = 0; i < FZ_NQ; ++i) {
        if (mode == 0) {
            q[i] = (fz_real)fz_joint(&s, i);
            qd[i] = (fz_real)(FUZZ_QD_MAX * fz_unit(&s));
            tau[i] = (fz_real)(2.0 * fz_torque_limit[i] * fz_unit(&s));
        } else {
            q[i] = fz_raw(&s);
            qd[i] = fz_raw(&s);
            tau[i] = fz_raw(&s);
        }
    }
    check(q, qd, tau, mode == 0);
    return 0;
}
