/* fuzz_ik.c: libFuzzer harness of <robot>_ik (closed-form inverse kinematics, 8 branches).
 *
 * Mode byte % 3:
 *   0  T a proper rigid transform: rotation from a normalised quaternion (4 words), translation
 *      in [-reach, reach]^3 (3 words);
 *   1  T = fk(q0) for q0 from 6 words over the joint limits widened by 25% (q = 0 exact at the
 *      midpoint word: the singular configurations);
 *   2  T raw: 16 reals bit for bit (NaN, inf, huge, not a rigid transform).
 * Asserted on every input (the header comment's contract):
 *   count in [0, 8] and equal to the number of branches with status >= 0; every status one of
 *   OK (0), IK_WRIST_SINGULAR (1), E_UNREACHABLE (-3), E_JOINT_LIMIT (-4),
 *   E_INVALID_ARGUMENT (-9); an unreachable or invalid branch has q zero; a valid branch has
 *   finite q, and so has an E_JOINT_LIMIT branch when every entry of T is moderate
 *   (|T_ij| <= REAL_MAX^(1/4): beyond, the extension a prismatic joint would need can overflow
 *   to inf, which is outside its limits, so E_JOINT_LIMIT is the right answer); a valid branch
 *   lies inside the joint limits (slack IK_LIMIT_TOL plus rounding); a T with a NaN or
 *   infinite entry gives count 0, every status E_INVALID_ARGUMENT and zero q.
 * Asserted for a rigid T (modes 0, 1): every valid branch reproduces the pose,
 *   max |fk(q)_ij - T_ij| <= FUZZ_IK_TOL over the 12 non-constant entries (rotation entries
 *   are unitless, translations in m, the robots' reach about 1 m).
 * Asserted in mode 1 when q0 lies inside the joint limits by a margin and away from the wrist
 *   singularity (where the solution moves q4 to 0 and q6 may then leave its limits): count >= 1.
 */
#include "fuzz_common.h"

#define FZ_BRANCHES 8

/* Pose tolerance: 16 sqrt(eps), double 2.4e-7, float 5.5e-3 (m; rotation entries unitless).
 * At a shoulder or elbow singularity a joint angle comes from sqrt(a) with a = 0 up to the
 * rounding of a (~eps), so the angle is off by ~sqrt(eps) and the tool by that times the lever
 * (~1 m): the fuzzer found stanford T = fk(0.033, 0, 0.3048, 0, 0, 0) solved with q2 = 6.1e-9
 * (pose error 6.3e-9) in double. Poses in the square-root clamping band (IK_REACH_TOL) just
 * beyond reach cost only second order there (~1e-10 measured at the boundary). Elsewhere the
 * error is ~1e-12 (double), ~1e-4 (float). */
#ifndef FUZZ_IK_TOL
#define FUZZ_IK_TOL (16.0 * sqrt(FZ_EPS))
#endif

/* Mode 1 completeness margin: q0 at least this far inside the limits (rad or m). */
#if FZ_IS_FLOAT
#define FZ_LIMIT_MARGIN 1e-2
#else
#define FZ_LIMIT_MARGIN 1e-6
#endif

static double worst_pose;

static void pose_from_quaternion(fz_stream *s, fz_real T[16])
{
    double w = fz_unit(s), x = fz_unit(s), y = fz_unit(s), z = fz_unit(s);
    const double n = sqrt(w * w + x * x + y * y + z * z);
    double R[9], p[3];
    int i;
    if (n < 1e-3) {
        w = 1.0;
        x = y = z = 0.0;
    } else {
        w /= n;
        x /= n;
        y /= n;
        z /= n;
    }
    R[0] = 1.0 - 2.0 * (y * y + z * z);
    R[1] = 2.0 * (x * y - w * z);
    R[2] = 2.0 * (x * z + w * y);
    R[3] = 2.0 * (x * y + w * z);
    R[4] = 1.0 - 2.0 * (x * x + z * z);
    R[5] = 2.0 * (y * z - w * x);
    R[6] = 2.0 * (x * z - w * y);
    R[7] = 2.0 * (y * z + w * x);
    R[8] = 1.0 - 2.0 * (x * x + y * y);
    for (i = 0; i < 3; ++i) {
        p[i] = FUZZ_REACH * fz_unit(s);
    }
    for (i = 0; i < 3; ++i) {
        T[4 * i + 0] = (fz_real)R[3 * i + 0];
        T[4 * i + 1] = (fz_real)R[3 * i + 1];
        T[4 * i + 2] = (fz_real)R[3 * i + 2];
        T[4 * i + 3] = (fz_real)p[i];
    }
    T[12] = T[13] = T[14] = (fz_real)0;
    T[15] = (fz_real)1;
}

static double pose_error(const fz_real T[16], const fz_real q[FZ_NQ])
{
    fz_real F[16];
    double err = 0.0;
    int i;
    FZ_FN(fk)(q, F);
    for (i = 0; i < 12; ++i) {
        const double d = fabs((double)F[i] - (double)T[i]);
        if (!(d <= err)) {
            err = d; /* NaN propagates: a NaN error fails the check below */
        }
    }
    return err;
}

static int inside_limits(const fz_real q[FZ_NQ], double margin)
{
    int j;
    for (j = 0; j < FZ_NQ; ++j) {
        if (!((double)q[j] >= fz_lower[j] + margin && (double)q[j] <= fz_upper[j] - margin)) {
            return 0;
        }
    }
    return 1;
}

static void check(const fz_real T[16], int rigid, const fz_real *q0)
{
    static const int documented[5] = {
        FZ_CODE(OK), FZ_CODE(IK_WRIST_SINGULAR), FZ_CODE(E_UNREACHABLE), FZ_CODE(E_JOINT_LIMIT),
        FZ_CODE(E_INVALID_ARGUMENT)
    };
    fz_real q[FZ_BRANCHES * FZ_NQ];
    int status[FZ_BRANCHES];
    int count, k, j, valid = 0;
    const int finite = fz_all_finite(T, 16);
    const int moderate = fz_all_moderate(T, 16);
    for (k = 0; k < FZ_BRANCHES * FZ_NQ; ++k) {
        q[k] = (fz_real)NAN; /* an output left unwritten shows as NaN */
    }
    for (k = 0; k < FZ_BRANCHES; ++k) {
        status[k] = 99;
    }
    fz_set_input(0, "T", T, 16);
    if (q0 != NULL) {
        fz_set_input(1, "q0", q0, FZ_NQ);
    }
    count = FZ_FN(ik)(T, q, status);
    if (count < 0 || count > FZ_BRANCHES) {
        fz_fail("ik", "count outside [0, 8]", count, FZ_BRANCHES);
    }
    for (k = 0; k < FZ_BRANCHES; ++k) {
        const fz_real *row = &q[FZ_NQ * k];
        if (!fz_status_in(status[k], documented, 5)) {
            fz_fail("ik", "undocumented branch status", status[k], k);
        }
        if (status[k] == FZ_CODE(E_UNREACHABLE) || status[k] == FZ_CODE(E_INVALID_ARGUMENT)) {
            if (!fz_all_zero(row, FZ_NQ)) {
                fz_fail("ik", "unreachable or invalid branch with q not zero", k, status[k]);
            }
            continue;
        }
        if (!fz_all_finite(row, FZ_NQ) && (status[k] >= 0 || moderate)) {
            fz_fail("ik", "non-finite q in a returned branch (branch, status)", k, status[k]);
        }
        if (status[k] < 0) {
            continue;
        }
        valid++;
        for (j = 0; j < FZ_NQ; ++j) {
            const double slack = (double)FZ_CODE(IK_LIMIT_TOL) + 8.0 * FZ_EPS * (1.0 + fabs(fz_upper[j]) + fabs(fz_lower[j]));
            if (!((double)row[j] >= fz_lower[j] - slack && (double)row[j] <= fz_upper[j] + slack)) {
                fz_fail("ik", "valid branch outside the joint limits (joint value, branch)", (double)row[j], k);
            }
        }
        if (rigid) {
            const double err = pose_error(T, row);
            fz_margin("ik_pose", err / FUZZ_IK_TOL, &worst_pose);
            if (!(err <= FUZZ_IK_TOL)) {
                fz_fail("ik", "valid branch: max |fk(q) - T| above tolerance", err, FUZZ_IK_TOL);
            }
        }
    }
    if (valid != count) {
        fz_fail("ik", "count differs from the number of valid branches", count, valid);
    }
    if (!finite && count != 0) {
        fz_fail("ik", "non-finite T with valid branches", count, 0);
    }
    if (!finite) {
        for (k = 0; k < FZ_BRANCHES; ++k) {
            if (status[k] != FZ_CODE(E_INVALID_ARGUMENT)) {
                fz_fail("ik", "non-finite T: branch status not E_INVALID_ARGUMENT", status[k], k);
            }
        }
    }
    if (q0 != NULL && inside_limits(q0, FZ_LIMIT_MARGIN)) {
        const double s5 = sin((double)q0[4]);
        if (s5 * s5 > 1e4 * (double)FZ_CODE(IK_WRIST_TOL) && count < 1) {
            fz_fail("ik", "T = fk(q0) with q0 inside the limits has no valid branch", count, 1);
        }
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz_stream s = fz_open(data, size);
    fz_real T[16];
    fz_real q0[FZ_NQ];
    int i;
    switch (fz_byte(&s) % 3) {
    case 0:
        pose_from_quaternion(&s, T);
        check(T, 1, NULL);
        break;
    case 1:
        for (i = 0; i < FZ_NQ; ++i) {
            q0[i] = (fz_real)fz_joint(&s, i);
        }
        FZ_FN(fk)(q0, T);
        check(T, 1, q0);
        break;
    default:
        for (i = 0; i < 16; ++i) {
            T[i] = fz_raw(&s);
        }
        check(T, 0, NULL);
        break;
    }
    return 0;
}
