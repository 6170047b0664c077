    // Intrinsic ZYX from (x, y, z, w) quaternions: the matrix of q / |q|, decomposed as above; the half-angle product.
    static final String QUATERNION_LAYOUT = "xyzw";
    static final boolean MATRICES = true;

    static double[] fromQuaternion(double[] q) {
        for (double v : q) {
            if (!Double.isFinite(v)) {
                throw refuse("the quaternion holds NaN or inf");
            }
        }
        double norm = Math.hypot(Math.hypot(q[0], q[1]), Math.hypot(q[2], q[3]));
        if (norm == 0) {
            throw refuse("the zero quaternion is not a rotation");
        }
        double x = q[0] / norm, y = q[1] / norm, z = q[2] / norm, w = q[3] / norm;
        return decompose(new double[] {
            1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
            2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
            2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y),
        });
    }

    static double[] toQuaternion(double[] a) {
        for (double v : a) {
            if (!Double.isFinite(v)) {
                throw refuse("angles must be finite");
            }
        }
        double s1 = Math.sin(a[0] / 2), c1 = Math.cos(a[0] / 2);
        double s2 = Math.sin(a[1] / 2), c2 = Math.cos(a[1] / 2);
        double s3 = Math.sin(a[2] / 2), c3 = Math.cos(a[2] / 2);
        return new double[] {
            c1 * c2 * s3 - s1 * s2 * c3, c1 * s2 * c3 + s1 * c2 * s3, s1 * c2 * c3 - c1 * s2 * s3,
            c1 * c2 * c3 + s1 * s2 * s3,
        };
    }
