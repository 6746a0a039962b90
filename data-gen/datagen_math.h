/*
 * datagen_math.h - deterministic exp, log, pow and sine/cosine (not public).
 *
 * Why not libm: IEEE-754 rounds + - * / and sqrt correctly, so they give the
 * same bits everywhere, but it does not require exp, log, pow, sin or cos to
 * be correctly rounded, and they are not: glibc, musl, macOS and the MSVC CRT
 * differ in the last bit for some arguments, and glibc itself changed its exp
 * and log in 2.28.  One differing ulp changes a generated float now and then,
 * and the output hashes the tests pin would break.  These versions use only
 * correctly rounded operations in a fixed order (compiled with
 * -ffp-contract=off), so their results are the same on every IEEE machine.
 * They are accurate to a few ulp, which is all a terrain generator needs.
 */
#ifndef VT_DATAGEN_MATH_H
#define VT_DATAGEN_MATH_H

/* e^x.  NaN -> NaN, overflow -> +inf, underflow -> 0 (or a subnormal). */
double vt__dg_exp(double x);

/* Natural logarithm.  x < 0 or NaN -> NaN, 0 -> -inf, +inf -> +inf. */
double vt__dg_log(double x);

/* x^y = exp(y * log(x)) for x > 0 (x == 0 gives 0 for y > 0); NaN for x < 0.
 * The relative error grows with |y * log(x)|: fine for the modest exponents
 * used here, not a general pow. */
double vt__dg_pow(double x, double y);

/* sin and cos of an angle in degrees, |deg| <= 1e9 (else both NaN).  The
 * reduction to [-45, 45] degrees is exact, so multiples of 90 degrees give
 * exact 0 and +-1. */
void vt__dg_sincos_deg(double deg, double *s, double *c);

#endif /* VT_DATAGEN_MATH_H */
