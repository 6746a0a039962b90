/*
 * datagen_math.c - deterministic elementary functions; see datagen_math.h
 * for why they exist.
 *
 * The algorithms are the textbook ones (Cody & Waite, "Software Manual for
 * the Elementary Functions", 1980; Muller, "Elementary Functions", 3rd ed.,
 * 2016): additive range reduction with a constant split in two parts, so
 * that k*LN2_HI is exact, then a Taylor polynomial of high enough degree on
 * the reduced interval, evaluated by Horner's rule.  Taylor coefficients
 * (rather than minimax ones) keep every constant a plain quotient that the
 * compiler folds with correct rounding.
 */
#include "datagen_math.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

/* ln 2 split as in fdlibm: LN2_HI has 32 trailing zero bits, so k * LN2_HI is
 * exact for |k| < 2^20. */
static const double LN2_HI = 0x1.62e42feep-1;
static const double LN2_LO = 0x1.a39ef35793c76p-33;
static const double INV_LN2 = 0x1.71547652b82fep0;
static const double SQRT2 = 0x1.6a09e667f3bcdp0;
static const double DEG_TO_RAD = 0x1.1df46a2529d39p-6; /* pi/180 */

/* x * 2^k for any int k with |k| <= 2200, by at most three exact scalings
 * (the last may round into the subnormal range). */
static double scale2(double x, int k)
{
    double p;
    uint64_t bits;
    while (k > 1000) {
        x *= 0x1p1000;
        k -= 1000;
    }
    while (k < -1000) {
        x *= 0x1p-1000;
        k += 1000;
    }
    bits = (uint64_t)(k + 1023) << 52;
    memcpy(&p, &bits, sizeof p);
    return x * p;
}

double vt__dg_exp(double x)
{
    double kd, r, p;
    int k;
    if (x != x)
        return x;
    if (x > 709.782712893384)
        return HUGE_VAL;
    if (x < -745.2)
        return 0.0;
    /* x = k ln2 + r, |r| <= ln2/2 (plus rounding). */
    kd = x * INV_LN2;
    k = (int)(kd < 0 ? kd - 0.5 : kd + 0.5);
    r = (x - (double)k * LN2_HI) - (double)k * LN2_LO;
    /* e^r by Taylor to degree 13: the remainder r^14/14! < 5e-18 for |r| < 0.35. */
    p = 1.0 / 6227020800.0;        /* 1/13! */
    p = p * r + 1.0 / 479001600.0; /* 1/12! */
    p = p * r + 1.0 / 39916800.0;  /* 1/11! */
    p = p * r + 1.0 / 3628800.0;   /* 1/10! */
    p = p * r + 1.0 / 362880.0;
    p = p * r + 1.0 / 40320.0;
    p = p * r + 1.0 / 5040.0;
    p = p * r + 1.0 / 720.0;
    p = p * r + 1.0 / 120.0;
    p = p * r + 1.0 / 24.0;
    p = p * r + 1.0 / 6.0;
    p = p * r + 0.5;
    p = p * r + 1.0;
    p = p * r + 1.0;
    return scale2(p, k);
}

double vt__dg_log(double x)
{
    uint64_t bits;
    int e;
    double m, f, s, s2, p, logm;
    if (x != x)
        return x;
    if (x < 0)
        return NAN;
    if (x == 0)
        return -HUGE_VAL;
    if (x == HUGE_VAL)
        return x;
    memcpy(&bits, &x, sizeof bits);
    e = (int)((bits >> 52) & 0x7ff);
    if (e == 0) { /* subnormal: make it normal first (exact) */
        x *= 0x1p54;
        memcpy(&bits, &x, sizeof bits);
        e = (int)((bits >> 52) & 0x7ff) - 54;
    }
    e -= 1023;
    bits = (bits & UINT64_C(0x000fffffffffffff)) | UINT64_C(0x3ff0000000000000);
    memcpy(&m, &bits, sizeof m); /* x = m * 2^e, m in [1, 2) */
    if (m > SQRT2) {
        m *= 0.5;
        e += 1;
    }
    /* m in (0.707, 1.415]: log m = 2 atanh(s), s = (m-1)/(m+1), |s| < 0.1716;
     * series to s^23, remainder < 1e-19. */
    f = m - 1.0; /* exact (Sterbenz) */
    s = f / (2.0 + f);
    s2 = s * s;
    p = 1.0 / 23.0;
    p = p * s2 + 1.0 / 21.0;
    p = p * s2 + 1.0 / 19.0;
    p = p * s2 + 1.0 / 17.0;
    p = p * s2 + 1.0 / 15.0;
    p = p * s2 + 1.0 / 13.0;
    p = p * s2 + 1.0 / 11.0;
    p = p * s2 + 1.0 / 9.0;
    p = p * s2 + 1.0 / 7.0;
    p = p * s2 + 1.0 / 5.0;
    p = p * s2 + 1.0 / 3.0;
    p = p * s2 + 1.0;
    logm = 2.0 * s * p;
    return (double)e * LN2_HI + ((double)e * LN2_LO + logm);
}

double vt__dg_pow(double x, double y)
{
    if (x != x || y != y || x < 0)
        return NAN;
    if (x == 0)
        return y > 0 ? 0.0 : (y == 0 ? 1.0 : HUGE_VAL);
    if (y == 0 || x == 1)
        return 1.0;
    return vt__dg_exp(y * vt__dg_log(x));
}

void vt__dg_sincos_deg(double deg, double *s, double *c)
{
    int64_t q;
    double r, x, x2, ps, pc, sn, cs;
    if (!(deg >= -1e9 && deg <= 1e9)) {
        *s = NAN;
        *c = NAN;
        return;
    }
    /* deg = 90 q + r.  r is a multiple of ulp(deg) below 46 in magnitude, so
     * the subtraction is exact; r is then within [-45, 45] up to rounding in
     * the choice of q, which the polynomials tolerate. */
    q = (int64_t)(deg < 0 ? deg / 90.0 - 0.5 : deg / 90.0 + 0.5);
    r = deg - (double)q * 90.0;
    x = r * DEG_TO_RAD;
    x2 = x * x;
    /* |x| <= pi/4: sin to x^17 and cos to x^16, remainders below 1e-19. */
    ps = -1.0 / 355687428096000.0;        /* -1/17! */
    ps = ps * x2 + 1.0 / 1307674368000.0; /* 1/15! */
    ps = ps * x2 - 1.0 / 6227020800.0;    /* 1/13! */
    ps = ps * x2 + 1.0 / 39916800.0;
    ps = ps * x2 - 1.0 / 362880.0;
    ps = ps * x2 + 1.0 / 5040.0;
    ps = ps * x2 - 1.0 / 120.0;
    ps = ps * x2 + 1.0 / 6.0;
    sn = x - x * x2 * ps;
    pc = -1.0 / 20922789888000.0;       /* -1/16! */
    pc = pc * x2 + 1.0 / 87178291200.0; /* 1/14! */
    pc = pc * x2 - 1.0 / 479001600.0;
    pc = pc * x2 + 1.0 / 3628800.0;
    pc = pc * x2 - 1.0 / 40320.0;
    pc = pc * x2 + 1.0 / 720.0;
    pc = pc * x2 - 1.0 / 24.0;
    pc = pc * x2 + 0.5;
    cs = 1.0 - x2 * pc;
    switch ((unsigned)(q & 3)) {
    case 0:
        *s = sn;
        *c = cs;
        break;
    case 1:
        *s = cs;
        *c = -sn;
        break;
    case 2:
        *s = -sn;
        *c = -cs;
        break;
    default:
        *s = -cs;
        *c = sn;
        break;
    }
}
