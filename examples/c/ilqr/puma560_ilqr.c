/* iLQR on the generated PUMA 560 discrete model: from rest at Q_START to rest at Q_GOAL in
 * HORIZON steps of DT, every torque within the arm's limits (PUMA560_TORQUE_LIMIT).
 *
 * Why iLQR and not a condensed linear MPC: the motion is large (up to 0.9 rad a joint), so a
 * model linearised once about the start is wrong along most of it; iLQR relinearises the
 * nonlinear step about the whole current trajectory every iteration, which is exactly what
 * puma560_step_derivatives gives (x+ = F(x, u), Fx, Fu), and it needs no QP solver: torque
 * limits are handled by clamping with the box-DDP rule (Tassa, Mansard and Todorov, ICRA
 * 2014): a control at its limit whose Newton step pushes outwards leaves the free set.
 *
 * C99, no allocation (the caller owns one ilqr_workspace), no state, statuses checked, float
 * or double as the generated header (-DPUMA560_REAL=float). Build and run:
 *   cc -std=c99 -Igenerated/c examples/c/ilqr/puma560_ilqr.c generated/c/puma560.c -lm
 * It prints the iterations, the cost, the final errors and the largest |tau| / limit, and
 * exits 0 when the target is reached within the limits. With -DILQR_SYSTICK (the Cortex-M4F
 * build of bench/ilqr_m4.py) it also prints the SysTick ticks of the iterations, and with
 * -DILQR_PRINT_CONTROLS the torques, which tests/test_ilqr_example.py replays. */
#include <stdio.h>

#include "puma560_control.h" /* PUMA560_TORQUE_LIMIT; it includes puma560.h */

typedef puma560_real real;

#define NQ PUMA560_NQ
#define NX (2 * NQ)
#define NU NQ
#define HORIZON 75
#define DT 0.02
#define MAX_ITERATIONS 60
#if PUMA560_REAL_IS_FLOAT
#define RELATIVE_TOL 1e-5 /* the cost's own float rounding is ~1e-7 of it */
#else
#define RELATIVE_TOL 1e-8
#endif

/* Cost: running 1/2 dt (e' Q e + (u - u_goal)' R (u - u_goal)) with e = x - x_goal and u_goal
 * the gravity torque at the goal, terminal 1/2 e' QF e. R_j = R_SCALE / limit_j^2. */
#define Q_POSITION 10.0
#define Q_VELOCITY 0.1
#define QF_POSITION 2000.0
#define QF_VELOCITY 200.0
#define R_SCALE 1.0

typedef struct {
    real x[HORIZON + 1][NX]; /* the nominal trajectory */
    real u[HORIZON][NU];
    real x_new[HORIZON + 1][NX]; /* the line search's trial */
    real u_new[HORIZON][NU];
    real fx[HORIZON][NX * NX]; /* the step's Jacobians along the nominal trajectory */
    real fu[HORIZON][NX * NU];
    real k[HORIZON][NU]; /* feed-forward and feedback of the backward pass */
    real gain[HORIZON][NU * NX];
} ilqr_workspace;

typedef struct {
    real x_goal[NX];
    real u_goal[NU];
    real u_max[NU];
    real q_run[NX]; /* dt Q, the running weights of the state error */
    real q_final[NX]; /* QF */
    real r[NU]; /* dt R */
} ilqr_problem;

static real clamp(real v, real limit)
{
    return v > limit ? limit : (v < -limit ? -limit : v);
}

static real absolute(real v)
{
    return v < 0 ? -v : v;
}

static real running_cost(const ilqr_problem *p, const real *x, const real *u)
{
    real c = 0;
    for (int i = 0; i < NX; ++i) {
        const real e = x[i] - p->x_goal[i];
        c += p->q_run[i] * e * e;
    }
    for (int j = 0; j < NU; ++j) {
        const real d = u[j] - p->u_goal[j];
        c += p->r[j] * d * d;
    }
    return (real)0.5 * c;
}

static real final_cost(const ilqr_problem *p, const real *x)
{
    real c = 0;
    for (int i = 0; i < NX; ++i) {
        const real e = x[i] - p->x_goal[i];
        c += p->q_final[i] * e * e;
    }
    return (real)0.5 * c;
}

/* x_next = F(x, u) by the generated step; PUMA560_OK or its status. */
static int step(const real *x, const real *u, real *x_next)
{
    const real dt[1] = {(real)DT};
    return puma560_step(x, x + NQ, u, dt, x_next, x_next + NQ);
}

/* Roll out from x[0] with u = clamp(u_ref + alpha k + K (x - x_ref)) into (xs, us), or with
 * alpha < 0 the controls us as they are; the cost, or -1 when a step failed. */
static real rollout(const ilqr_problem *p, ilqr_workspace *w, real alpha, real xs[][NX],
                    real us[][NU])
{
    real cost = 0;
    for (int t = 0; t < HORIZON; ++t) {
        if (alpha >= 0) {
            for (int j = 0; j < NU; ++j) {
                real v = w->u[t][j] + alpha * w->k[t][j];
                for (int i = 0; i < NX; ++i) {
                    v += w->gain[t][j * NX + i] * (xs[t][i] - w->x[t][i]);
                }
                us[t][j] = clamp(v, p->u_max[j]);
            }
        }
        cost += running_cost(p, xs[t], us[t]);
        if (step(xs[t], us[t], xs[t + 1]) != PUMA560_OK) {
            return -1;
        }
    }
    return cost + final_cost(p, xs[HORIZON]);
}

/* Solve H z = b for the symmetric H of size m (row stride NU) by LDL^T in place; 0 when a
 * pivot is not positive (then the regularisation grows). */
static int ldlt_solve(real h[NU * NU], int m, real *b, int columns, int stride)
{
    for (int j = 0; j < m; ++j) {
        for (int k = 0; k < j; ++k) {
            h[j * NU + j] -= h[j * NU + k] * h[j * NU + k] * h[k * NU + k];
        }
        if (!(h[j * NU + j] > 0)) {
            return 0;
        }
        for (int i = j + 1; i < m; ++i) {
            for (int k = 0; k < j; ++k) {
                h[i * NU + j] -= h[i * NU + k] * h[j * NU + k] * h[k * NU + k];
            }
            h[i * NU + j] /= h[j * NU + j];
        }
    }
    for (int c = 0; c < columns; ++c) {
        for (int i = 0; i < m; ++i) {
            for (int k = 0; k < i; ++k) {
                b[i * stride + c] -= h[i * NU + k] * b[k * stride + c];
            }
        }
        for (int i = m - 1; i >= 0; --i) {
            b[i * stride + c] /= h[i * NU + i];
            for (int k = i + 1; k < m; ++k) {
                b[i * stride + c] -= h[k * NU + i] * b[k * stride + c];
            }
        }
    }
    return 1;
}

/* The backward pass with regularisation mu on Quu; 0 when Quu was not positive definite.
 * Sets k and K and the expected reduction's two terms (d1 alpha + d2 alpha^2 / 2). */
static int backward(const ilqr_problem *p, ilqr_workspace *w, real mu, real *d1, real *d2)
{
    real vx[NX], vxx[NX * NX];
    for (int i = 0; i < NX; ++i) {
        vx[i] = p->q_final[i] * (w->x[HORIZON][i] - p->x_goal[i]);
        for (int j = 0; j < NX; ++j) {
            vxx[i * NX + j] = i == j ? p->q_final[i] : 0;
        }
    }
    *d1 = *d2 = 0;
    for (int t = HORIZON - 1; t >= 0; --t) {
        const real *fx = w->fx[t], *fu = w->fu[t];
        real qx[NX], qu[NU], qxx[NX * NX], quu[NU * NU], qux[NU * NX], vfx[NX * NX],
            vfu[NX * NU];
        /* V_xx Fx and V_xx Fu, then the expansions of Q (Li and Todorov 2004, eq. 4) */
        for (int i = 0; i < NX; ++i) {
            for (int j = 0; j < NX; ++j) {
                real s = 0;
                for (int k = 0; k < NX; ++k) {
                    s += vxx[i * NX + k] * fx[k * NX + j];
                }
                vfx[i * NX + j] = s;
            }
            for (int j = 0; j < NU; ++j) {
                real s = 0;
                for (int k = 0; k < NX; ++k) {
                    s += vxx[i * NX + k] * fu[k * NU + j];
                }
                vfu[i * NU + j] = s;
            }
        }
        for (int i = 0; i < NX; ++i) {
            const real weight = p->q_run[i];
            real s = weight * (w->x[t][i] - p->x_goal[i]);
            for (int k = 0; k < NX; ++k) {
                s += fx[k * NX + i] * vx[k];
            }
            qx[i] = s;
            for (int j = 0; j < NX; ++j) {
                real h = i == j ? weight : 0;
                for (int k = 0; k < NX; ++k) {
                    h += fx[k * NX + i] * vfx[k * NX + j];
                }
                qxx[i * NX + j] = h;
            }
        }
        for (int a = 0; a < NU; ++a) {
            real s = p->r[a] * (w->u[t][a] - p->u_goal[a]);
            for (int k = 0; k < NX; ++k) {
                s += fu[k * NU + a] * vx[k];
            }
            qu[a] = s;
            for (int b = 0; b < NU; ++b) {
                real h = a == b ? p->r[a] + mu : 0;
                for (int k = 0; k < NX; ++k) {
                    h += fu[k * NU + a] * vfu[k * NU + b];
                }
                quu[a * NU + b] = h;
            }
            for (int j = 0; j < NX; ++j) {
                real h = 0;
                for (int k = 0; k < NX; ++k) {
                    h += fu[k * NU + a] * vfx[k * NX + j];
                }
                qux[a * NX + j] = h;
            }
        }
        /* box-DDP: a control at its limit whose step would push it further is fixed */
        int free_index[NU], m = 0;
        for (int a = 0; a < NU; ++a) {
            const real u = w->u[t][a];
            const int at_upper = u >= p->u_max[a] && qu[a] < 0;
            const int at_lower = u <= -p->u_max[a] && qu[a] > 0;
            if (!at_upper && !at_lower) {
                free_index[m++] = a;
            }
        }
        real h[NU * NU], rhs[NU * (NX + 1)];
        for (int a = 0; a < m; ++a) {
            for (int b = 0; b < m; ++b) {
                h[a * NU + b] = quu[free_index[a] * NU + free_index[b]];
            }
            rhs[a * (NX + 1)] = -qu[free_index[a]];
            for (int j = 0; j < NX; ++j) {
                rhs[a * (NX + 1) + 1 + j] = -qux[free_index[a] * NX + j];
            }
        }
        if (m > 0 && !ldlt_solve(h, m, rhs, NX + 1, NX + 1)) {
            return 0;
        }
        real *k = w->k[t], *gain = w->gain[t];
        for (int a = 0; a < NU; ++a) {
            k[a] = 0;
            for (int j = 0; j < NX; ++j) {
                gain[a * NX + j] = 0;
            }
        }
        for (int a = 0; a < m; ++a) {
            k[free_index[a]] = rhs[a * (NX + 1)];
            for (int j = 0; j < NX; ++j) {
                gain[free_index[a] * NX + j] = rhs[a * (NX + 1) + 1 + j];
            }
        }
        /* V_x = Qx + K' Quu k + K' Qu + Qux' k; V_xx = Qxx + K' Quu K + K' Qux + Qux' K */
        real quu_k[NU], quu_gain[NU * NX];
        for (int a = 0; a < NU; ++a) {
            real s = 0;
            for (int b = 0; b < NU; ++b) {
                s += quu[a * NU + b] * k[b];
            }
            quu_k[a] = s;
            *d1 += k[a] * qu[a];
            *d2 += k[a] * s;
            for (int j = 0; j < NX; ++j) {
                real g = 0;
                for (int b = 0; b < NU; ++b) {
                    g += quu[a * NU + b] * gain[b * NX + j];
                }
                quu_gain[a * NX + j] = g;
            }
        }
        for (int i = 0; i < NX; ++i) {
            real s = qx[i];
            for (int a = 0; a < NU; ++a) {
                s += gain[a * NX + i] * (quu_k[a] + qu[a]) + qux[a * NX + i] * k[a];
            }
            vx[i] = s;
        }
        for (int i = 0; i < NX; ++i) {
            for (int j = 0; j <= i; ++j) {
                real s = qxx[i * NX + j];
                for (int a = 0; a < NU; ++a) {
                    s += gain[a * NX + i] * (quu_gain[a * NX + j] + qux[a * NX + j]) +
                         qux[a * NX + i] * gain[a * NX + j];
                }
                vxx[i * NX + j] = vxx[j * NX + i] = s;
            }
        }
    }
    return 1;
}

/* Linearise the step along the nominal trajectory; PUMA560_OK or the first failure. */
static int linearise(ilqr_workspace *w)
{
    const real dt[1] = {(real)DT};
    real x_next[NX];
    for (int t = 0; t < HORIZON; ++t) {
        const int status = puma560_step_derivatives(w->x[t], w->x[t] + NQ, w->u[t], dt, x_next,
                                                    x_next + NQ, w->fx[t], w->fu[t]);
        if (status != PUMA560_OK) {
            return status;
        }
    }
    return PUMA560_OK;
}

#ifdef ILQR_SYSTICK
/* SysTick (24 bits, counting down at the processor clock): each iteration is timed alone,
 * far below one wrap, and the ticks summed */
#define SYST_CSR (*(volatile unsigned long *)0xE000E010UL)
#define SYST_RVR (*(volatile unsigned long *)0xE000E014UL)
#define SYST_CVR (*(volatile unsigned long *)0xE000E018UL)
static unsigned long long iteration_ticks;
#define TICKS_START() const unsigned long ticks_start = SYST_CVR
#define TICKS_ADD() (iteration_ticks += (ticks_start - SYST_CVR) & 0xFFFFFFUL)
#else
#define TICKS_START() (void)0
#define TICKS_ADD() (void)0
#endif

/* The iLQR iterations from the initial controls in w->u and the state w->x[0]; the number of
 * iterations taken (the cost in *cost), or -1 when a step or a backward pass failed. */
static int solve(const ilqr_problem *p, ilqr_workspace *w, real *cost)
{
    *cost = rollout(p, w, (real)-1, w->x, w->u);
    if (*cost < 0) {
        return -1;
    }
    real mu = (real)1e-6;
    for (int iteration = 1; iteration <= MAX_ITERATIONS; ++iteration) {
        TICKS_START();
        if (linearise(w) != PUMA560_OK) {
            return -1;
        }
        real d1 = 0, d2 = 0;
        while (!backward(p, w, mu, &d1, &d2)) {
            mu *= 10;
            if (mu > (real)1e6) {
                return -1;
            }
        }
        /* backtracking: a trial is accepted when it lowers the cost by a fraction of the
         * reduction the quadratic model expects, -(d1 alpha + d2 alpha^2 / 2) */
        int accepted = 0;
        real trial = *cost;
        for (real alpha = 1; alpha > (real)1e-3; alpha *= (real)0.5) {
            for (int i = 0; i < NX; ++i) {
                w->x_new[0][i] = w->x[0][i];
            }
            trial = rollout(p, w, alpha, w->x_new, w->u_new);
            const real expected = -(alpha * d1 + (real)0.5 * alpha * alpha * d2);
            if (trial >= 0 && trial < *cost && (*cost - trial) > (real)1e-4 * expected) {
                accepted = 1;
                break;
            }
        }
        if (!accepted) {
            TICKS_ADD();
            mu *= 10;
            if (mu > (real)1e6) {
                return iteration; /* no descent left: converged as far as the precision allows */
            }
            continue;
        }
        const real improvement = *cost - trial;
        for (int t = 0; t <= HORIZON; ++t) {
            for (int i = 0; i < NX; ++i) {
                w->x[t][i] = w->x_new[t][i];
            }
            if (t < HORIZON) {
                for (int j = 0; j < NU; ++j) {
                    w->u[t][j] = w->u_new[t][j];
                }
            }
        }
        *cost = trial;
        TICKS_ADD();
        mu = mu > (real)1e-8 ? mu / 10 : mu;
        if (improvement < (real)RELATIVE_TOL * trial) {
            return iteration;
        }
    }
    return MAX_ITERATIONS;
}

static ilqr_workspace workspace; /* static storage: no allocation, off the stack */

int main(void)
{
    static const real q_start[NQ] = {(real)0.0, (real)-0.6, (real)0.4,
                                     (real)0.0, (real)0.5,  (real)0.0};
    static const real q_goal[NQ] = {(real)0.8, (real)-0.2, (real)-0.4,
                                    (real)0.6, (real)0.9,  (real)-0.5};
    const real limits[NU] = PUMA560_TORQUE_LIMIT;
    ilqr_problem p;
    real hold[NU];
    for (int j = 0; j < NQ; ++j) {
        p.x_goal[j] = q_goal[j];
        p.x_goal[NQ + j] = 0;
        p.u_max[j] = limits[j];
        p.r[j] = (real)(DT * R_SCALE / ((double)limits[j] * (double)limits[j]));
        p.q_run[j] = (real)(DT * Q_POSITION);
        p.q_run[NQ + j] = (real)(DT * Q_VELOCITY);
        p.q_final[j] = (real)QF_POSITION;
        p.q_final[NQ + j] = (real)QF_VELOCITY;
        workspace.x[0][j] = q_start[j];
        workspace.x[0][NQ + j] = 0;
    }
    puma560_gravity(q_goal, p.u_goal);
    puma560_gravity(q_start, hold);
    for (int t = 0; t < HORIZON; ++t) {
        for (int j = 0; j < NU; ++j) {
            workspace.u[t][j] = hold[j]; /* start from holding the arm at rest */
        }
    }
#ifdef ILQR_SYSTICK
    SYST_RVR = 0xFFFFFFUL;
    SYST_CVR = 0UL;
    SYST_CSR = 5UL;
    unsigned long calibration = 100000UL;
    unsigned long start = SYST_CVR;
    __asm volatile("1:\n\tsubs %0, %0, #1\n\tbne 1b" : "+r"(calibration) : : "cc");
    printf("calibration 200000 %lu\n", (start - SYST_CVR) & 0xFFFFFFUL);
#endif
    real cost = 0;
    const int iterations = solve(&p, &workspace, &cost);
    if (iterations < 0) {
        printf("iLQR failed\n");
        return 1;
    }
    double position_error = 0.0, velocity_error = 0.0, torque_ratio = 0.0;
    for (int j = 0; j < NQ; ++j) {
        const double e = (double)absolute(workspace.x[HORIZON][j] - q_goal[j]);
        const double v = (double)absolute(workspace.x[HORIZON][NQ + j]);
        position_error = e > position_error ? e : position_error;
        velocity_error = v > velocity_error ? v : velocity_error;
    }
    for (int t = 0; t < HORIZON; ++t) {
        for (int j = 0; j < NU; ++j) {
            const double ratio = (double)absolute(workspace.u[t][j]) / (double)limits[j];
            torque_ratio = ratio > torque_ratio ? ratio : torque_ratio;
        }
    }
#ifdef ILQR_PRINT_CONTROLS
    for (int t = 0; t < HORIZON; ++t) {
        printf("u %d", t);
        for (int j = 0; j < NU; ++j) {
            printf(" %.17g", (double)workspace.u[t][j]);
        }
        printf("\n");
    }
#endif
    printf("iterations %d\n", iterations);
#ifdef ILQR_SYSTICK
    printf("iteration ticks %llu\n", iteration_ticks);
#endif
    printf("cost %.9g\n", (double)cost);
    printf("final position error %.3g rad\n", position_error);
    printf("final velocity error %.3g rad/s\n", velocity_error);
    printf("largest |tau| / limit %.4f\n", torque_ratio);
    const int reached = position_error < 1e-2 && velocity_error < 5e-2 && torque_ratio <= 1.0;
    printf("%s\n", reached ? "target reached within the torque limits" : "target missed");
    printf("done\n");
    return reached ? 0 : 1;
}
