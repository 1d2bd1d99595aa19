/* The SINCOS hook of the generated C: a user routine that counts its calls. Built once with
 * -DPUMA560_SINCOS=counting_sincos and once without; both print model's outputs at one
 * state, and the counting build also prints how often the routine ran. */
#include <math.h>
#include <stdio.h>

#include "puma560.h"

#ifdef PUMA560_SINCOS
static long calls = 0;

void counting_sincos(puma560_real x, puma560_real *s, puma560_real *c)
{
    ++calls;
    *s = sin(x);
    *c = cos(x);
}
#endif

int main(void)
{
    const puma560_real q[6] = {0.1, -0.7, 0.9, 0.3, -1.1, 0.5};
    const puma560_real qd[6] = {0.4, -0.2, 0.8, -1.0, 0.6, 0.3};
    puma560_real T[16], J[36], A[36], h[6], G[6];
    puma560_model(q, qd, T, J, A, h, G);
    for (int i = 0; i < 16; ++i) {
        printf("%.17g\n", T[i]);
    }
    for (int i = 0; i < 36; ++i) {
        printf("%.17g %.17g\n", J[i], A[i]);
    }
    for (int i = 0; i < 6; ++i) {
        printf("%.17g %.17g\n", h[i], G[i]);
    }
#ifdef PUMA560_SINCOS
    fprintf(stderr, "calls %ld\n", calls);
#endif
    return 0;
}
