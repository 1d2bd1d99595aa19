/* fuzz_jacobian_inverse.c: libFuzzer harness of <robot>_jacobian_inverse.
 *
 * Mode byte % 2:
 *   0  q from 6 words over the joint limits widened by 25% (q = 0 exact at the midpoint word);
 *   1  q raw: 6 reals bit for bit (NaN, inf, huge, subnormal, -0.0).
 * Asserted on every input (the header comment's contract):
 *   the status is one the header documents for jacobian_inverse (FUZZ_STATUS_JACOBIAN_INVERSE);
 *   a status other than OK comes with Jinv all zero;
 *   OK comes with a finite Jinv; a q with a NaN or infinite entry gives E_INVALID_ARGUMENT.
 * Asserted for OK and |q| <= 100 (rad or m): Jinv inverts J = jacobian0(q),
 *   max |J Jinv - I| <= FUZZ_JINV_TOL * kappa,  kappa = ||J||_1 ||Jinv||_1,
 * the 1-norm condition number estimate from the computed inverse. An inverse computed with
 * relative rounding error eps per operation has a residual of order eps * kappa; the constant
 * allows for the few hundred operations of the closed form (puma560) or the elimination
 * (stanford): double 1e-12 (4500 eps), float 1e-4 (840 eps).
 */
#include "fuzz_common.h"

#ifndef FUZZ_JINV_TOL
#if FZ_IS_FLOAT
#define FUZZ_JINV_TOL 1e-4
#else
#define FUZZ_JINV_TOL 1e-12
#endif
#endif

static double worst_residual;

static double norm1(const double M[36])
{
    double best = 0.0;
    int i, j;
    for (j = 0; j < 6; ++j) {
        double sum = 0.0;
        for (i = 0; i < 6; ++i) {
            sum += fabs(M[6 * i + j]);
        }
        if (!(sum <= best)) {
            best = sum;
        }
    }
    return best;
}

static void check(const fz_real q[FZ_NQ])
{
    static const int documented[] = FUZZ_STATUS_JACOBIAN_INVERSE;
    const int n_documented = (int)(sizeof documented / sizeof documented[0]);
    fz_real Jinv[36], J[36];
    double Jd[36], Xd[36];
    double residual = 0.0, kappa, bound;
    int status, i, j, k;
    const int finite = fz_all_finite(q, FZ_NQ);
    for (i = 0; i < 36; ++i) {
        Jinv[i] = (fz_real)NAN; /* an output left unwritten shows as NaN */
    }
    fz_set_input(0, "q", q, FZ_NQ);
    status = FZ_FN(jacobian_inverse)(q, Jinv);
    if (!fz_status_in(status, documented, n_documented)) {
        fz_fail("jacobian_inverse", "undocumented status", status, 0);
    }
    if (finite != (status != FZ_CODE(E_INVALID_ARGUMENT))) {
        fz_fail("jacobian_inverse", "E_INVALID_ARGUMENT if and only if q is not finite", status, finite);
    }
    if (status != FZ_CODE(OK)) {
        if (!fz_all_zero(Jinv, 36)) {
            fz_fail("jacobian_inverse", "failure status with Jinv not zero", status, 0);
        }
        return;
    }
    if (!fz_all_finite(Jinv, 36)) {
        fz_fail("jacobian_inverse", "OK with a non-finite Jinv", status, 0);
    }
    if (!fz_all_within(q, FZ_NQ, FZ_PHYSICAL_Q)) {
        return;
    }
    FZ_FN(jacobian0)(q, J);
    for (i = 0; i < 36; ++i) {
        Jd[i] = (double)J[i];
        Xd[i] = (double)Jinv[i];
    }
    kappa = norm1(Jd) * norm1(Xd);
    if (!isfinite(kappa)) {
        fz_fail("jacobian_inverse", "OK with a non-finite condition estimate", kappa, 0);
    }
    for (i = 0; i < 6; ++i) {
        for (j = 0; j < 6; ++j) {
            double sum = (i == j) ? -1.0 : 0.0;
            double d;
            for (k = 0; k < 6; ++k) {
                sum += Jd[6 * i + k] * Xd[6 * k + j];
            }
            d = fabs(sum);
            if (!(d <= residual)) {
                residual = d;
            }
        }
    }
    bound = FUZZ_JINV_TOL * kappa;
    fz_margin("jacobian_inverse_residual", residual / bound, &worst_residual);
    if (!(residual <= bound)) {
        fz_fail("jacobian_inverse", "OK but max |J Jinv - I| above FUZZ_JINV_TOL * kappa", residual, bound);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz_stream s = fz_open(data, size);
    fz_real q[FZ_NQ];
    int i;
    const int mode = fz_byte(&s) % 2;
    for (i = 0; i < FZ_NQ; ++i) {
        q[i] = mode == 0 ? (fz_real)fz_joint(&s, i) : fz_raw(&s);
    }
    check(q);
    return 0;
}
