/* eulerlab template (C): a shared library with a C ABI for `eulerlab check lib:...`.
 *
 * It implements the sequence {{SEQ}} ({{KIND}}): {{FORMULA}}, angles in radians.
 * Fill in compose_row and decompose_row in the first marked region below and, if you have them,
 * the quaternion functions in the second (optional).
 *
 *   build:  make                      (-> libeuler.so)
 *   check:  eulerlab check lib:./libeuler.so --seq {{SEQ}}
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
/* compose_row: a[3], angles of {{SEQ}} in argument order (radians) -> r[9], R row-major.
 * decompose_row: r[9], R row-major -> a[3], angles (canonical box: {{RANGES}}). */
static void compose_row(const double *a, double *r) {
    (void)a;
    refuse(r, 9); /* not implemented */
}

static void decompose_row(const double *r, double *a) {
    (void)r;
    refuse(a, 3); /* not implemented */
}
/* ==== eulerlab: end of your implementation ==== */

/* ==== eulerlab: your quaternion functions below (optional) ==== */
/* from_quaternion_row: q[4], in the order you check them with (--quaternion-layout wxyz: w first,
 *   xyzw: w last) -> a[3], angles (canonical box as for decompose_row).
 * to_quaternion_row: a[3], angles of {{SEQ}} (radians) -> q[4], in that order (either sign).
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
