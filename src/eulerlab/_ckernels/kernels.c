/*
 * eulerlab's compiled compose / decompose kernels for C-contiguous float64 batches.
 *
 * The method is the one of eulerlab/_kernels.py, operation for operation (read its docstring):
 * every sequence is mapped onto XYZ (Tait-Bryan) or XYX (proper Euler) by a signed permutation
 * of the axes, which is exact, and the angles come from threshold-free formulas. What this file
 * adds is speed: one pass over the data, all temporaries in registers or in a block that stays in
 * L1, and loops that the compiler vectorises (one clone per x86-64 level, picked at load time).
 *
 * Agreement with the numpy path (checked by tests/test_ckernels.py): every operation is the numpy
 * kernels', in the same order and without contracted multiply-adds (-ffp-contract=off), except
 * the elementary functions: el_atan2 and el_sincos below replace numpy's SIMD arctan2 and libm's
 * sin and cos. All four are within one ulp of the correctly rounded value, so compose agrees with
 * numpy to 2 ulps of 1 and decompose to 2 ulps of pi; angles beyond el_sincos' reduction
 * (|x| > 2^19 pi/2) use libm, bit for bit as numpy.
 *
 * The ABI is plain C (no Python headers), loaded with ctypes: one shared object serves every
 * Python version. EULERLAB_KERNELS_ABI changes whenever a signature does.
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>

#define EULERLAB_KERNELS_ABI 1

/* glibc 2.35 gave hypot a new symbol version (a faster implementation; both are within 1 ulp) and a
 * library linked on a newer system asks for it, so it would not load below glibc 2.35. The first version
 * is still in every libm: linking it keeps the wheel's manylinux tag at what the other calls need. */
#if defined(__GLIBC__) && defined(__x86_64__)
__asm__(".symver hypot,hypot@GLIBC_2.2.5");
#endif

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__) && \
    !defined(EULERLAB_NO_CLONES)
#define EL_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define EL_CLONES
#endif

#if defined(_WIN32)
#define EL_EXPORT __declspec(dllexport)
#else
#define EL_EXPORT __attribute__((visibility("default")))
#endif

/* Rows per block: decompose's nine planes of BLOCK doubles take 36 KiB (L1 here: 48 KiB), compose's
 * fifteen 60 KiB (L2). */
#define BLOCK 512

#ifndef EL_SOURCE_HASH
#define EL_SOURCE_HASH "unknown"
#endif

/* The ABI version, and the hash of the source this library was built from (build.py's). */
EL_EXPORT int eulerlab_kernels_abi(void) { return EULERLAB_KERNELS_ABI; }
EL_EXPORT const char *eulerlab_kernels_source(void) { return EL_SOURCE_HASH; }

/* --- atan2 ------------------------------------------------------------------------------------
 * fdlibm's atan (argument reduction to |r| < 7/16 about atan(0), atan(1/2), atan(1), atan(3/2),
 * atan(inf), then an odd polynomial), with two changes that make it branch-free and a little more
 * accurate: the interval is chosen by comparing |y| with multiples of |x| (no division first),
 * and the reduced argument is formed from y and x directly, (2|y| - |x|) / (2|x| + |y|) instead of
 * (2t - 1) / (2 + t) with t = |y/x| already rounded; about 1/2 and 1 the numerators are exact by
 * Sterbenz's lemma (about 3/2 only up to |y| = 2|x|). Quadrants and signed zeros follow C99's
 * atan2 for finite input below ~1e307 (the denominators 2|x| + |y| must not overflow; decompose
 * passes entries of a rotation, and pairs scaled to max-norm 1).
 *
 * The constants are fdlibm's (s_atan.c, e_atan2.c):
 * Copyright (C) 1993 by Sun Microsystems, Inc. All rights reserved.
 * Developed at SunPro, a Sun Microsystems, Inc. business.
 * Permission to use, copy, modify, and distribute this software is freely granted, provided
 * that this notice is preserved.
 */
#define AT0 3.33333333333329318027e-01
#define AT1 -1.99999999998764832476e-01
#define AT2 1.42857142725034663711e-01
#define AT3 -1.11111104054623557880e-01
#define AT4 9.09088713343650656196e-02
#define AT5 -7.69187620504482999495e-02
#define AT6 6.66107313738753120669e-02
#define AT7 -5.83357013379057348645e-02
#define AT8 4.97687799461593236017e-02
#define AT9 -3.65315727442169155270e-02
#define AT10 1.62858201153657823623e-02
#define PI 3.1415926535897931160e+00
#define PI_LO 1.2246467991473531772e-16

static inline double el_atan2(double y, double x) {
    const double ax = fabs(x), ay = fabs(y);
    /* interval of t = ay / ax: [0, 7/16), [7/16, 11/16), [11/16, 19/16), [19/16, 39/16), rest;
       ay == 0 (also (0, 0): atan2(+-0, +-0) is +-0 or +-pi) belongs to the first */
    const int k1 = ay >= 0.4375 * ax && ay != 0, k2 = k1 && ay >= 0.6875 * ax, k3 = k2 && ay >= 1.1875 * ax,
              k4 = k3 && ay >= 2.4375 * ax;
    double num = ay, den = ay == 0 ? 1.0 : ax, hi = 0.0, lo = 0.0;
    if (k1) num = 2 * ay - ax, den = 2 * ax + ay, hi = 4.63647609000806093515e-01, lo = 2.26987774529616870924e-17;
    if (k2) num = ay - ax, den = ax + ay, hi = 7.85398163397448278999e-01, lo = 3.06161699786838301793e-17;
    if (k3) num = (ay - ax) - 0.5 * ax, den = ax + 1.5 * ay, hi = 9.82793723247329054082e-01,
            lo = 1.39033110312309984516e-17;
    if (k4) num = -ax, den = ay, hi = 1.57079632679489655800e+00, lo = 6.12323399573676603587e-17;
    const double r = num / den;
    const double z = r * r, w = z * z;
    const double s1 = z * (AT0 + w * (AT2 + w * (AT4 + w * (AT6 + w * (AT8 + w * AT10)))));
    const double s2 = w * (AT1 + w * (AT3 + w * (AT5 + w * (AT7 + w * AT9))));
    double a = k1 ? hi - ((r * (s1 + s2) - lo) - r) : r - r * (s1 + s2);
    /* signbit() does not vectorise; copysign does. a >= 0 here, so copysign is the negation. */
    a = x < 0 || (ay == 0 && copysign(1.0, x) < 0) ? PI - (a - PI_LO) : a; /* x = -0: pi/2 unless y = 0 */
    return copysign(a, y);
}

EL_CLONES EL_EXPORT void eulerlab_atan2(const double *y, const double *x, double *out, int64_t n) {
    for (int64_t i = 0; i < n; i++) out[i] = el_atan2(y[i], x[i]);
}

/* --- decompose ---------------------------------------------------------------------------------
 * One row: e[9] the canonical entries (row-major), out[3] the angles in argument order. Returns
 * whether the row is at the exact lock on the side used for the base angle. split: use the "split"
 * policy's base at the exact lock (hypot, a libm call: only for the few locked rows, so that the
 * main loop still vectorises); otherwise the base is 0 there.
 */
static inline int decompose_row(const double *e, int proper, int negate3, int intrinsic, int use_third, int split,
                                double *out) {
    const double m00 = e[0], m01 = e[1], m02 = e[2], m10 = e[3], m11 = e[4], m12 = e[5], m20 = e[6], m21 = e[7],
                 m22 = e[8];
    double h, b2, kappa, y, x, b3y, b3x, b1y, b1x;
    if (proper) {
        h = sqrt(0.5 * (m01 * m01 + m02 * m02 + m10 * m10 + m20 * m20));
        b2 = el_atan2(h, m00);
        kappa = copysign(1.0, m00);
        y = m21 - kappa * m12;
        x = m11 + kappa * m22;
        b3y = m01, b3x = m02, b1y = m10, b1x = -m20;
    } else {
        h = sqrt(0.5 * (m00 * m00 + m01 * m01 + m12 * m12 + m22 * m22));
        b2 = el_atan2(m02, h);
        kappa = copysign(1.0, m02);
        y = m21 + kappa * m10;
        x = m11 - kappa * m20;
        b3y = -m01, b3x = m00, b1y = -m12, b1x = m22;
    }
    double by = use_third ? b3y : b1y, bx = use_third ? b3x : b1x;
    const int locked = by == 0 && bx == 0;
    if (split && locked) { /* base = C / 2 (times kappa for b3): the half-angle vector of (x, y) */
        const double r = hypot(x, y);
        const double half_y = x + r == 0 && y == 0 ? 1.0 : y;
        by = use_third ? kappa * half_y : half_y;
        bx = x + r;
    } else if (locked) {
        bx = 1.0; /* the numpy path's bx + 1 with bx == +-0 */
    }
    const double scale = fabs(bx) > fabs(by) ? fabs(bx) : fabs(by);
    bx = bx / scale, by = by / scale;
    const double base = el_atan2(by, bx);
    double b1, b3;
    if (use_third) {
        const double kby = kappa * by;
        b3 = base;
        b1 = el_atan2(y * bx - x * kby, x * bx + y * kby);
    } else {
        b1 = base;
        b3 = kappa * el_atan2(y * bx - x * by, x * bx + y * by);
    }
    if (negate3) b3 = -b3;
    out[0] = intrinsic ? b1 : b3;
    out[1] = b2;
    out[2] = intrinsic ? b3 : b1;
    return locked;
}

/* The screen of _validation.surely_ok on the canonical rows (a signed permutation of R's entries,
 * so max |M M^T - I| = max |R R^T - I|): rows 0 and 1 orthonormal and row 2 their cross product,
 * each to limit. False for NaN. */
static inline int surely_ok(const double *e, double limit) {
    /* each test on its own (a NaN fails it), not a running maximum (which would skip a NaN) */
    return (fabs(e[0] * e[0] + e[1] * e[1] + e[2] * e[2] - 1) <= limit) &
           (fabs(e[3] * e[3] + e[4] * e[4] + e[5] * e[5] - 1) <= limit) &
           (fabs(e[0] * e[3] + e[1] * e[4] + e[2] * e[5]) <= limit) &
           (fabs(e[6] - (e[1] * e[5] - e[2] * e[4])) <= limit) &
           (fabs(e[7] - (e[2] * e[3] - e[0] * e[5])) <= limit) &
           (fabs(e[8] - (e[0] * e[4] - e[1] * e[3])) <= limit);
}

/* m: n row-major 3 x 3 matrices. entry[p * 3 + q]: the flat index in m's row of canonical entry
 * (p, q), sign[p * 3 + q] its sign (see _kernels.canonical). flags: bit 0 proper Euler, bit 1 the
 * third angle negated (odd Tait-Bryan), bit 2 intrinsic. lock: 0 "third", 1 "first", 2 "split".
 * out: n x 3 angles (radians, argument order). screened[i]: 1 when row i passed the screen at
 * screen_tol / 8, else 0 (those rows need the exact check, _validation.matrix_status). */
EL_CLONES EL_EXPORT void eulerlab_decompose(const double *m, int64_t n, const int32_t *entry, const int32_t *sign,
                                            int32_t flags, int32_t lock, double screen_tol, double *out,
                                            uint8_t *screened) {
    double P[9][BLOCK], e[9], row_out[3];
    uint8_t locked[BLOCK];
    const int proper = flags & 1, negate3 = (flags >> 1) & 1, intrinsic = (flags >> 2) & 1;
    const int use_third = intrinsic == (lock != 1);
    const double limit = screen_tol / 8;
    for (int64_t start = 0; start < n; start += BLOCK) {
        const int64_t nb = n - start < BLOCK ? n - start : BLOCK;
        const double *rows = m + 9 * start;
        double *o = out + 3 * start;
        for (int k = 0; k < 9; k++) { /* canonical planes: each loop vectorises (a strided load) */
            const int32_t at = entry[k];
            if (sign[k] < 0)
                for (int64_t j = 0; j < nb; j++) P[k][j] = -rows[9 * j + at];
            else
                for (int64_t j = 0; j < nb; j++) P[k][j] = rows[9 * j + at];
        }
        for (int64_t j = 0; j < nb; j++) {
            double ej[9];
            for (int k = 0; k < 9; k++) ej[k] = P[k][j];
            screened[start + j] = (uint8_t)surely_ok(ej, limit);
            locked[j] = (uint8_t)decompose_row(ej, proper, negate3, intrinsic, use_third, 0, o + 3 * j);
        }
        if (lock == 2)
            for (int64_t j = 0; j < nb; j++)
                if (locked[j]) {
                    for (int k = 0; k < 9; k++) e[k] = P[k][j];
                    decompose_row(e, proper, negate3, intrinsic, use_third, 1, row_out);
                    o[3 * j] = row_out[0], o[3 * j + 1] = row_out[1], o[3 * j + 2] = row_out[2];
                }
    }
}

/* --- sin and cos --------------------------------------------------------------------------------
 * fdlibm's kernels on [-pi/4, pi/4] (musl's __sin / __cos, with a tail y of the reduced argument)
 * after Cody-Waite reduction by pi/2 in three 33-bit parts, done branch-free (every round always,
 * each with an exact two-sum), which is good to far beyond a double for |x| <= 2^19 pi/2. Beyond
 * that bound (and for the rare caller that needs it) compose falls back to libm's sin and cos.
 * Constants (e_rem_pio2.c, k_sin.c, k_cos.c) under the fdlibm notice above.
 */
#define S1 -1.66666666666666324348e-01
#define S2 8.33333333332248946124e-03
#define S3 -1.98412698298579493134e-04
#define S4 2.75573137070700676789e-06
#define S5 -2.50507602534068634195e-08
#define S6 1.58969099521155010221e-10
#define C1 4.16666666666666019037e-02
#define C2 -1.38888888888741095749e-03
#define C3 2.48015872894767294178e-05
#define C4 -2.75573143513906633035e-07
#define C5 2.08757232129817482790e-09
#define C6 -1.13596475577881948265e-11
#define INVPIO2 6.36619772367581382433e-01
#define PIO2_1 1.57079632673412561417e+00
#define PIO2_1T 6.07710050650619224932e-11
#define PIO2_2 6.07710050630396597660e-11
#define PIO2_2T 2.02226624879595063154e-21
#define PIO2_3 2.02226624871116645580e-21
#define PIO2_3T 8.47842766036889956997e-32
#define REDUCTION_LIMIT 823549.6653865476 /* 2^19 pi/2 */

static inline double kernel_sin(double x, double y) {
    const double z = x * x, w = z * z, v = z * x;
    const double r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    return x - ((z * (0.5 * y - v * r) - y) - v * S1);
}

static inline double kernel_cos(double x, double y) {
    const double z = x * x, w = z * z;
    const double r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    const double hz = 0.5 * z, v = 1.0 - hz;
    return v + (((1.0 - v) - hz) + (z * r - x * y));
}

/* q mod 4 for an integer-valued double, in double (a conversion to an integer type would be
 * undefined for the inf, NaN and huge values compose also passes through here). */
static inline double quadrant(double q) { return q - 4.0 * floor(q * 0.25); }

/* a + b = head + *err exactly, whatever the magnitudes (Knuth's two-sum). */
static inline double two_sum(double a, double b, double *err) {
    const double s = a + b, bb = s - a;
    *err = (a - (s - bb)) + (b - bb);
    return s;
}

/* sin and cos of |x| <= REDUCTION_LIMIT (NaN for inf and NaN). */
static inline void el_sincos(double x, double *s, double *c) {
    const double fn = nearbyint(x * INVPIO2);
    /* x - fn (PIO2_1 + PIO2_2 + PIO2_3 + PIO2_3T), pi/2 to 152 bits. The products with the 33-bit
       parts are exact (|fn| < 2^20); x - fn PIO2_1 is exact by Sterbenz's lemma; the two-sums keep
       what the next subtractions round off, so the reduced argument is good to ~2^-100 relative. */
    double e2, e3, y1;
    const double r2 = two_sum(x - fn * PIO2_1, -(fn * PIO2_2), &e2);
    const double r3 = two_sum(r2, -(fn * PIO2_3), &e3);
    const double y0 = two_sum(r3, (e2 + e3) - fn * PIO2_3T, &y1);
    const double ks = kernel_sin(y0, y1), kc = kernel_cos(y0, y1);
    const double n = quadrant(fn);
    *s = x == 0 ? x : n == 0 ? ks : n == 1 ? kc : n == 2 ? -ks : -kc; /* x == 0: sin(-0) is -0 */
    *c = n == 0 ? kc : n == 1 ? -ks : n == 2 ? -kc : ks;
}

/* sin and cos of an angle in degrees: the exact reduction of _kernels._sincos to the nearest
 * multiple of 90 (so that cos(90 deg) == 0), then the kernels, or libm (as numpy) where the
 * remainder is not within 45 deg (angles beyond ~1e16 deg, where a / 90 is no longer exact). */
static inline int el_sincos_degrees(double a, double *s, double *c, int use_libm) {
    const double q = nearbyint(a / 90.0); /* numpy's round: half to even */
    const double rd = a - 90.0 * q, r = rd * (PI / 180.0);
    const int far = !(fabs(rd) <= 45.0); /* also NaN */
    double sr, cr;
    if (use_libm)
        sr = sin(r), cr = cos(r);
    else
        sr = kernel_sin(r, 0.0), cr = kernel_cos(r, 0.0);
    const double n = quadrant(q);
    *s = n == 0 ? sr : n == 1 ? cr : n == 2 ? -sr : -cr;
    *c = n == 0 ? cr : n == 1 ? -sr : n == 2 ? -cr : sr;
    return far;
}

/* For the tests: the sin and cos that compose uses, of |x| <= REDUCTION_LIMIT (radians) or any x (degrees). */
EL_CLONES EL_EXPORT void eulerlab_sincos(const double *x, double *s, double *c, int64_t n, int32_t degrees) {
    if (degrees)
        for (int64_t i = 0; i < n; i++) {
            if (el_sincos_degrees(x[i], s + i, c + i, 0)) el_sincos_degrees(x[i], s + i, c + i, 1);
        }
    else
        for (int64_t i = 0; i < n; i++) el_sincos(x[i], s + i, c + i);
}

/* --- compose -------------------------------------------------------------------------------- */
/* angles: n rows of n_axes angles (argument order). source[r * 3 + c]: the canonical entry
 * (flat index) that output entry (r, c) is, sign[r * 3 + c] its sign. flags as for decompose;
 * bit 3: degrees. out: n row-major 3 x 3 matrices. */
EL_CLONES EL_EXPORT void eulerlab_compose(const double *angles, int64_t n, int32_t n_axes, const int32_t *source,
                                          const int32_t *sign, int32_t flags, double *out) {
    double S[3][BLOCK], C[3][BLOCK], Q[9][BLOCK];
    const int proper = flags & 1, negate3 = (flags >> 1) & 1, intrinsic = (flags >> 2) & 1,
              degrees = (flags >> 3) & 1;
    for (int64_t start = 0; start < n; start += BLOCK) {
        const int64_t nb = n - start < BLOCK ? n - start : BLOCK;
        const double *a = angles + n_axes * start;
        for (int k = 0; k < 3; k++) {
            const int col = intrinsic ? k : n_axes - 1 - k; /* extrinsic: the reversed order */
            if (k >= n_axes) { /* two- and one-axis sequences: zero angles, exactly */
                for (int64_t j = 0; j < nb; j++) S[k][j] = 0.0, C[k][j] = 1.0;
            } else if (degrees) {
                int far = 0;
                for (int64_t j = 0; j < nb; j++)
                    far |= el_sincos_degrees(a[n_axes * j + col], &S[k][j], &C[k][j], 0);
                if (far) /* remainders beyond 45 deg: libm, as the numpy path */
                    for (int64_t j = 0; j < nb; j++) {
                        const double x = a[n_axes * j + col];
                        double s0, c0;
                        if (el_sincos_degrees(x, &s0, &c0, 0)) el_sincos_degrees(x, &S[k][j], &C[k][j], 1);
                    }
            } else {
                int far = 0;
                for (int64_t j = 0; j < nb; j++) {
                    const double x = a[n_axes * j + col];
                    el_sincos(x, &S[k][j], &C[k][j]);
                    far |= fabs(x) > REDUCTION_LIMIT;
                }
                if (far) /* beyond the three-part reduction: libm's (Payne-Hanek) reduction */
                    for (int64_t j = 0; j < nb; j++) {
                        const double x = a[n_axes * j + col];
                        if (fabs(x) > REDUCTION_LIMIT && isfinite(x)) S[k][j] = sin(x), C[k][j] = cos(x);
                    }
            }
        }
        if (proper) /* XYX (two loops, not a branch in one, so that each vectorises) */
            for (int64_t j = 0; j < nb; j++) {
                const double s1 = S[0][j], c1 = C[0][j], s2 = S[1][j], c2 = C[1][j], s3 = S[2][j], c3 = C[2][j];
                Q[0][j] = c2, Q[1][j] = s2 * s3, Q[2][j] = s2 * c3;
                Q[3][j] = s1 * s2, Q[4][j] = c1 * c3 - s1 * c2 * s3, Q[5][j] = -c1 * s3 - s1 * c2 * c3;
                Q[6][j] = -c1 * s2, Q[7][j] = s1 * c3 + c1 * c2 * s3, Q[8][j] = c1 * c2 * c3 - s1 * s3;
            }
        else /* XYZ with b3 = eps * a3 */
            for (int64_t j = 0; j < nb; j++) {
                const double s1 = S[0][j], c1 = C[0][j], s2 = S[1][j], c2 = C[1][j], c3 = C[2][j];
                const double s3 = negate3 ? -S[2][j] : S[2][j];
                Q[0][j] = c2 * c3, Q[1][j] = -c2 * s3, Q[2][j] = s2;
                Q[3][j] = c1 * s3 + s1 * s2 * c3, Q[4][j] = c1 * c3 - s1 * s2 * s3, Q[5][j] = -s1 * c2;
                Q[6][j] = s1 * s3 - c1 * s2 * c3, Q[7][j] = s1 * c3 + c1 * s2 * s3, Q[8][j] = c1 * c2;
            }
        double *o = out + 9 * start;
        for (int e = 0; e < 9; e++) {
            const double *q = Q[source[e]];
            if (sign[e] < 0)
                for (int64_t j = 0; j < nb; j++) o[9 * j + e] = -q[j];
            else
                for (int64_t j = 0; j < nb; j++) o[9 * j + e] = q[j];
        }
    }
}
