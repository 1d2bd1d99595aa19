/* examples/c/poly_sincos.c against libm: the largest error in units in the last place of
 * libm's double result (float: of the double result rounded to float) over a dense grid of
 * joint-sized angles and a few hundred points near multiples of pi/2, and the special
 * values (signed zeros, the fast range's ends, infinities, NaN), one line each. */
#include <math.h>
#include <stdio.h>

#include "poly_sincos.h"

static double ulps(double got, double want)
{
    const double unit = nextafter(fabs(want), (double)INFINITY) - fabs(want);
    return fabs(got - want) / unit;
}

static double ulpsf(float got, double want)
{
    const float rounded = (float)fabs(want);
    const double unit = (double)(nextafterf(rounded, INFINITY) - rounded);
    return fabs((double)got - want) / unit;
}

static void check(double x, double *worst, double *worst_f)
{
    double s, c;
    poly_sincos(x, &s, &c);
    const double es = ulps(s, sin(x)), ec = ulps(c, cos(x));
    *worst = fmax(*worst, fmax(es, ec));
    const float xf = (float)x;
    float sf, cf;
    poly_sincosf(xf, &sf, &cf);
    const double fs = ulpsf(sf, sin((double)xf)), fc = ulpsf(cf, cos((double)xf));
    *worst_f = fmax(*worst_f, fmax(fs, fc));
}

int main(void)
{
    double worst = 0.0, worst_f = 0.0;
    for (long i = -1000000; i <= 1000000; ++i) {
        check((double)i * 1.0e-4 * (1.0 + (double)(i % 13) * 1.0e-10), &worst, &worst_f);
    }
    for (int k = -200; k <= 200; ++k) { /* where r is tiny */
        const double x = (double)k * 1.5707963267948966;
        check(x, &worst, &worst_f);
        check(nextafter(x, (double)INFINITY), &worst, &worst_f);
        check(nextafter(x, -(double)INFINITY), &worst, &worst_f);
    }
    for (double x = 1.0; x <= 1.0e5; x *= 1.37) { /* up to the double range's end */
        check(x, &worst, &worst_f);
        check(-x, &worst, &worst_f);
    }
    printf("grid %.3f %.3f\n", worst, worst_f);
    const double specials[] = {0.0, -0.0, 1.0e5, -1.0e5, 1.0e5 + 1.0, 1.0e300, (double)INFINITY, -(double)INFINITY, (double)NAN};
    for (unsigned i = 0; i < sizeof specials / sizeof specials[0]; ++i) {
        double s, c;
        poly_sincos(specials[i], &s, &c);
        printf("double %.17g %.17g %.17g\n", specials[i], s, c);
    }
    const float specials_f[] = {0.0f, -0.0f, 2000.0f, -2000.0f, 2001.0f, 3.0e38f, INFINITY, -INFINITY, NAN};
    for (unsigned i = 0; i < sizeof specials_f / sizeof specials_f[0]; ++i) {
        float s, c;
        poly_sincosf(specials_f[i], &s, &c);
        printf("float %.9g %.9g %.9g\n", (double)specials_f[i], (double)s, (double)c);
    }
    return 0;
}
