/* Sine and cosine by reduction modulo pi/2 and Taylor polynomials: see poly_sincos.h.
 *
 * x = k pi/2 + r with k the nearest integer to x 2/pi and r = ((x - k P1) - k P2) - k P3,
 * where P1 + P2 + P3 is pi/2 to 99 bits (double; 48 in float) and P1, P2 have few enough
 * bits (33; 12 in float) that k P1 and k P2 are exact for the k of the fast range, so r is
 * as accurate as its last subtraction. On |r| <= pi/4 the Taylor series stopped after
 * r^17/17! (sine) and r^16/16! (cosine) leave less than 1e-18 (r^9/9!, r^10/10! in float:
 * below 2e-9); evaluated by Horner's rule in r^2. */
#include "poly_sincos.h"

#include <math.h>

/* the quadrant k mod 4 picks (sin x, cos x) from (sin r, cos r) */
#define POLY_QUADRANT(k, sr, cr, s, c)                                                  \
    switch ((unsigned)(k) & 3u) {                                                       \
    case 0u: *(s) = (sr); *(c) = (cr); break;                                           \
    case 1u: *(s) = (cr); *(c) = -(sr); break;                                          \
    case 2u: *(s) = -(sr); *(c) = -(cr); break;                                         \
    default: *(s) = -(cr); *(c) = (sr); break;                                          \
    }

void poly_sincos(double x, double *s, double *c)
{
    if (!(fabs(x) <= 1e5)) { /* also infinities and NaN */
        *s = sin(x);
        *c = cos(x);
        return;
    }
    if (x == 0.0) { /* keeps the sign of a zero */
        *s = x;
        *c = 1.0;
        return;
    }
    const double kf = x * 0x1.45f306dc9c883p-1; /* 2/pi */
    const int k = (int)(kf >= 0.0 ? kf + 0.5 : kf - 0.5);
    const double kd = (double)k;
    const double r = ((x - kd * 0x1.921fb544p+0) - kd * 0x1.0b4611a6p-34) - kd * 0x1.3198a2e037073p-69;
    const double z = r * r;
    const double sr = r + r * z * (-1.0 / 6.0 + z * (1.0 / 120.0 + z * (-1.0 / 5040.0 + z * (1.0 / 362880.0
        + z * (-1.0 / 39916800.0 + z * (1.0 / 6227020800.0 + z * (-1.0 / 1307674368000.0
        + z * (1.0 / 355687428096000.0))))))));
    const double cr = 1.0 + z * (-0.5 + z * (1.0 / 24.0 + z * (-1.0 / 720.0 + z * (1.0 / 40320.0
        + z * (-1.0 / 3628800.0 + z * (1.0 / 479001600.0 + z * (-1.0 / 87178291200.0
        + z * (1.0 / 20922789888000.0))))))));
    POLY_QUADRANT(k, sr, cr, s, c)
}

void poly_sincosf(float x, float *s, float *c)
{
    if (!(fabsf(x) <= 2000.0f)) {
        *s = sinf(x);
        *c = cosf(x);
        return;
    }
    if (x == 0.0f) {
        *s = x;
        *c = 1.0f;
        return;
    }
    const float kf = x * 0x1.45f306p-1f;
    const int k = (int)(kf >= 0.0f ? kf + 0.5f : kf - 0.5f);
    const float kd = (float)k;
    const float r = ((x - kd * 0x1.922p+0f) - kd * -0x1.2aep-18f) - kd * -0x1.de973ep-31f;
    const float z = r * r;
    const float sr = r + r * z * (-1.0f / 6.0f + z * (1.0f / 120.0f + z * (-1.0f / 5040.0f
        + z * (1.0f / 362880.0f))));
    const float cr = 1.0f + z * (-0.5f + z * (1.0f / 24.0f + z * (-1.0f / 720.0f
        + z * (1.0f / 40320.0f + z * (-1.0f / 3628800.0f)))));
    POLY_QUADRANT(k, sr, cr, s, c)
}
