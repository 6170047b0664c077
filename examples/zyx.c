/* examples/zyx.c is `eulerlab adapters template c --seq ZYX` with the marked region filled in by
 * tests/templates/c/correct.c (tests/test_templates.py keeps the three in step). */
/* eulerlab template (C): a shared library with a C ABI for `eulerlab check lib:...`.
 *
 * It implements the sequence ZYX (intrinsic Tait-Bryan): R = Rz(a1) Ry(a2) Rx(a3), angles in radians.
 * Fill in compose_row and decompose_row in the first marked region below and, if you have them,
 * the quaternion functions in the second (optional).
 *
 *   build:  make                      (-> libeuler.so)
 *   check:  eulerlab check lib:./libeuler.so --seq ZYX
 *           (with the quaternion functions: add --quaternion-layout wxyz or xyzw, their order)
 *
 * eulerlab loads the library with ctypes in an isolated worker process (a crash or a hang is a
 * failure of the input that caused it) and calls, one row per call, radians, row-major:
 *
 *   void compose(const double *in, double *out);    3 angles in argument order -> 9 entries of R
 *   void decompose(const double *in, double *out);  9 entries of R (out[3 * i + j] = R_ij) -> 3 angles
 *
 * and, when eulerlab check is given --quaternion-layout, the quaternion pair (4 components):
 *
 *   void from_quaternion(const double *in, double *out);  4 components -> 3 angles
 *   void to_quaternion(const double *in, double *out);    3 angles -> 4 components
 *
 * A function refuses a row (bad input: NaN, a reflection, ...) by writing NaN into ALL of that
 * row's outputs: eulerlab counts that as the right answer to bad input (a ValueError) and as a
 * failure on valid input. Write every output entry: one left unwritten is reported as a bug.
 * (For n rows per call, export `void SYMBOL(const double *in, double *out, size_t n)` and pass
 * --batched to eulerlab check.)
 */
#include <math.h>
#include <stddef.h>

#if defined(_WIN32)
#define EULERLAB_EXPORT __declspec(dllexport)
#else
#define EULERLAB_EXPORT __attribute__((visibility("default")))
#endif

/* Refuses a row: NaN in all of its n outputs. */
static void refuse(double *out, size_t n) {
    for (size_t i = 0; i < n; i++) out[i] = NAN;
}

/* ==== eulerlab: your implementation below ==== */
/* Intrinsic ZYX, R = Rz(a1) Ry(a2) Rx(a3): eulerlab's threshold-free algorithm (src/eulerlab/_kernels.py). */
static void compose_row(const double *a, double *r) {
    for (int k = 0; k < 3; k++) {
        if (!isfinite(a[k])) {
            refuse(r, 9); /* angles must be finite */
            return;
        }
    }
    double s1 = sin(a[0]), c1 = cos(a[0]);
    double s2 = sin(a[1]), c2 = cos(a[1]);
    double s3 = sin(a[2]), c3 = cos(a[2]);
    double m[9] = {c1 * c2, c1 * s2 * s3 - s1 * c3, c1 * s2 * c3 + s1 * s3,
                   s1 * c2, s1 * s2 * s3 + c1 * c3, s1 * s2 * c3 - c1 * s3,
                   -s2,     c2 * s3,                c2 * c3};
    for (int k = 0; k < 9; k++) r[k] = m[k];
}

static void decompose_row(const double *r, double *a) {
    double scale = 0;
    for (int k = 0; k < 9; k++) {
        if (!isfinite(r[k])) {
            refuse(a, 3); /* the matrix holds NaN or inf */
            return;
        }
        scale = fmax(scale, fabs(r[k]));
    }
    if (scale == 0) {
        refuse(a, 3); /* the zero matrix is not a rotation */
        return;
    }
    /* det's sign from the matrix scaled to max-norm 1 (no overflow), then max |R R^T - I|. */
    double q[9];
    for (int k = 0; k < 9; k++) q[k] = r[k] / scale;
    double det = q[0] * (q[4] * q[8] - q[5] * q[7]) - q[1] * (q[3] * q[8] - q[5] * q[6]) +
                 q[2] * (q[3] * q[7] - q[4] * q[6]);
    double dev = 0;
    for (int i = 0; i < 3; i++)
        for (int k = i; k < 3; k++) {
            double dot = r[3 * i] * r[3 * k] + r[3 * i + 1] * r[3 * k + 1] + r[3 * i + 2] * r[3 * k + 2];
            dev = fmax(dev, fabs(dot - (i == k ? 1.0 : 0.0)));
        }
    if (det < 0 || !(dev <= 1e-6)) {
        refuse(a, 3); /* a reflection, or far from orthogonal */
        return;
    }
    /* Canonical XYZ entries m_pq of R (ZYX maps onto XYZ with b1 = a1, b2 = a2, b3 = -a3). */
    double m00 = r[8], m01 = r[7], m02 = -r[6];
    double m10 = r[5], m11 = r[4], m12 = -r[3];
    double m20 = -r[2], m21 = -r[1], m22 = r[0];
    double h = sqrt(0.5 * (m00 * m00 + m01 * m01 + m12 * m12 + m22 * m22));
    double b2 = atan2(m02, h);
    double kappa = copysign(1.0, m02);
    /* (y, x) is a positive multiple of (sin C, cos C), C = b1 + kappa * b3, from O(1) entries. */
    double y = m21 + kappa * m10, x = m11 - kappa * m20;
    double by = -m01, bx = m00; /* b3 = atan2(by, bx); at the exact lock b3 = 0 (third angle 0) */
    if (by == 0 && bx == 0) bx = 1;
    double s = fmax(fabs(bx), fabs(by));
    bx /= s;
    by /= s;
    double b3 = atan2(by, bx);
    double kby = kappa * by;
    double b1 = atan2(y * bx - x * kby, x * bx + y * kby);
    a[0] = b1;
    a[1] = b2;
    a[2] = -b3;
}
/* ==== eulerlab: end of your implementation ==== */

/* ==== eulerlab: your quaternion functions below (optional) ==== */
/* from_quaternion_row: q[4], in the order you check them with (--quaternion-layout wxyz: w first,
 *   xyzw: w last) -> a[3], angles (canonical box as for decompose_row).
 * to_quaternion_row: a[3], angles of ZYX (radians) -> q[4], in that order (either sign).
 * Hamilton quaternions (v -> q v q*); a q that is not unit stands for q / |q|.
 * With quaternion functions only, define EULERLAB_MATRICES as 0: compose and decompose are then
 * not exported (a library with only quaternion functions is a complete target). */
#define EULERLAB_MATRICES 1

static void from_quaternion_row(const double *q, double *a) {
    (void)q;
    refuse(a, 3); /* not implemented */
}

static void to_quaternion_row(const double *a, double *q) {
    (void)a;
    refuse(q, 4); /* not implemented */
}
/* ==== eulerlab: end of your quaternion functions ==== */

#if EULERLAB_MATRICES
EULERLAB_EXPORT void compose(const double *in, double *out) { compose_row(in, out); }

EULERLAB_EXPORT void decompose(const double *in, double *out) { decompose_row(in, out); }
#endif

EULERLAB_EXPORT void from_quaternion(const double *in, double *out) { from_quaternion_row(in, out); }

EULERLAB_EXPORT void to_quaternion(const double *in, double *out) { to_quaternion_row(in, out); }
