/* Sine and cosine of one angle without a libm call on joint-sized angles, for the generated
 * code's SINCOS hook: build with -DPUMA560_SINCOS=poly_sincos (double) or
 * -DPUMA560_REAL=float -DPUMA560_SINCOS=poly_sincosf, and compile poly_sincos.c beside it.
 *
 * |x| <= 1e5 (double) or 2000 (float): reduction by pi/2 in three parts and Taylor
 * polynomials on |r| <= pi/4; the error against libm stays within about one unit in the last
 * place (measured by tests/test_poly_sincos.py). Larger, infinite or NaN arguments go to
 * libm's sin and cos. */
#ifndef POLY_SINCOS_H
#define POLY_SINCOS_H

void poly_sincos(double x, double *s, double *c);
void poly_sincosf(float x, float *s, float *c);

#endif
