/* Firmware-style use of the generated PUMA 560 code: caller-owned buffers, no allocation,
 * every status checked. Build (double): cc -std=c99 -Igenerated/c examples/c/puma560_demo.c
 * generated/c/puma560.c -lm; add -DPUMA560_REAL=float for single precision. */
#include <stdio.h>

#include "puma560.h"

static void print_matrix(const char *name, const puma560_real *m, int rows, int cols)
{
    printf("%s =\n", name);
    for (int i = 0; i < rows; ++i) {
        for (int j = 0; j < cols; ++j) {
            printf(" %10.6f", (double)m[i * cols + j]);
        }
        printf("\n");
    }
}

int main(void)
{
    const puma560_real q[PUMA560_NQ] = {(puma560_real)0.1, (puma560_real)0.7, (puma560_real)-0.4,
                                        (puma560_real)0.3, (puma560_real)0.9, (puma560_real)-1.2};
    puma560_real T[16];
    puma560_real J[6 * PUMA560_NQ];
    puma560_real x[6];
    puma560_real Ja[6 * PUMA560_NQ];

    puma560_fk(q, T);
    print_matrix("T", T, 4, 4);
    puma560_jacobian0(q, J);
    print_matrix("J0", J, 6, PUMA560_NQ);
    puma560_fk_pose(q, x);
    print_matrix("pose (x y z roll pitch yaw)", x, 1, 6);
    if (puma560_fk_pose_jacobian(q, Ja) != PUMA560_OK) {
        printf("roll-pitch-yaw singularity\n");
        return 1;
    }
    print_matrix("Ja", Ja, 6, PUMA560_NQ);
    return 0;
}
