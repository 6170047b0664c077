/* Intrinsic ZYX from (w, x, y, z) quaternions (--quaternion-layout wxyz): the matrix of q / |q|,
 * decomposed as above; the half-angle product. */
#define EULERLAB_MATRICES 1

static void from_quaternion_row(const double *q, double *a) {
    for (int k = 0; k < 4; k++) {
        if (!isfinite(q[k])) {
            refuse(a, 3); /* the quaternion holds NaN or inf */
            return;
        }
    }
    double norm = hypot(hypot(q[0], q[1]), hypot(q[2], q[3]));
    if (norm == 0) {
        refuse(a, 3); /* the zero quaternion is not a rotation */
        return;
    }
    double w = q[0] / norm, x = q[1] / norm, y = q[2] / norm, z = q[3] / norm;
    double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
                   2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                   2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
    decompose_row(r, a);
}

static void to_quaternion_row(const double *a, double *q) {
    for (int k = 0; k < 3; k++) {
        if (!isfinite(a[k])) {
            refuse(q, 4); /* angles must be finite */
            return;
        }
    }
    double s1 = sin(a[0] / 2), c1 = cos(a[0] / 2);
    double s2 = sin(a[1] / 2), c2 = cos(a[1] / 2);
    double s3 = sin(a[2] / 2), c3 = cos(a[2] / 2);
    q[0] = c1 * c2 * c3 + s1 * s2 * s3;
    q[1] = c1 * c2 * s3 - s1 * s2 * c3;
    q[2] = c1 * s2 * c3 + s1 * c2 * s3;
    q[3] = s1 * c2 * c3 - c1 * s2 * s3;
}
