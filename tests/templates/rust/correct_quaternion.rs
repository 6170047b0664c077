// Intrinsic ZYX from (w, x, y, z) quaternions: the matrix of q / |q|, decomposed as above; the half-angle product.
const QUATERNION_LAYOUT: &str = "wxyz";
const MATRICES: bool = true;

fn from_quaternion(q: &Quaternion) -> Result<Angles, String> {
    if !q.iter().all(|v| v.is_finite()) {
        return Err("the quaternion holds NaN or inf".to_string());
    }
    let norm = q[0].hypot(q[1]).hypot(q[2].hypot(q[3]));
    if norm == 0.0 {
        return Err("the zero quaternion is not a rotation".to_string());
    }
    let (w, x, y, z) = (q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm);
    decompose(&[
        1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y),
        2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x),
        2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y),
    ])
}

fn to_quaternion(a: &Angles) -> Result<Quaternion, String> {
    if !a.iter().all(|v| v.is_finite()) {
        return Err("angles must be finite".to_string());
    }
    let ((s1, c1), (s2, c2), (s3, c3)) = ((a[0] / 2.0).sin_cos(), (a[1] / 2.0).sin_cos(), (a[2] / 2.0).sin_cos());
    Ok([c1 * c2 * c3 + s1 * s2 * s3, c1 * c2 * s3 - s1 * s2 * c3, c1 * s2 * c3 + s1 * c2 * s3, s1 * c2 * c3 - c1 * s2 * s3])
}
