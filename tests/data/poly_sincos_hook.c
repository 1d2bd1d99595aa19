/* The PUMA 560's model, inverse and forward dynamics at 200 states (|q| < 2.5 rad) drawn by
 * a fixed generator, one value per line: built once with libm's sine and cosine
 * and once with -DPUMA560_SINCOS=poly_sincos (or poly_sincosf in float), to compare. */
#include <stdio.h>

#include "puma560.h"

static unsigned long state = 12345u;

static double uniform(double low, double high) /* a fixed linear congruential generator */
{
    state = (state * 1103515245u + 12345u) % 2147483648u;
    return low + (high - low) * (double)state / 2147483648.0;
}

static void print(const puma560_real *v, int n)
{
    for (int i = 0; i < n; ++i) {
        printf("%.17g\n", (double)v[i]);
    }
}

int main(void)
{
    for (int k = 0; k < 200; ++k) {
        puma560_real q[6], qd[6], qdd[6];
        for (int i = 0; i < 6; ++i) {
            q[i] = (puma560_real)uniform(-2.5, 2.5);
            qd[i] = (puma560_real)uniform(-1.0, 1.0);
            qdd[i] = (puma560_real)uniform(-2.0, 2.0);
        }
        puma560_real T[16], J[36], A[36], h[6], G[6], tau[6], back[6];
        puma560_model(q, qd, T, J, A, h, G);
        puma560_inverse_dynamics(q, qd, qdd, tau);
        const int status = puma560_forward_dynamics(q, qd, tau, back);
        print(T, 16);
        print(J, 36);
        print(A, 36);
        print(h, 6);
        print(G, 6);
        print(tau, 6);
        print(back, 6);
        printf("%d\n", status);
    }
    return 0;
}
