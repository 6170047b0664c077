// Intrinsic ZYX, R = Rz(a1) Ry(a2) Rx(a3): eulerlab's threshold-free algorithm (src/eulerlab/_kernels.py).
fn compose(a: &Angles) -> Result<Matrix, String> {
    if !a.iter().all(|v| v.is_finite()) {
        return Err("angles must be finite".to_string());
    }
    let ((s1, c1), (s2, c2), (s3, c3)) = (a[0].sin_cos(), a[1].sin_cos(), a[2].sin_cos());
    Ok([
        c1 * c2, c1 * s2 * s3 - s1 * c3, c1 * s2 * c3 + s1 * s3,
        s1 * c2, s1 * s2 * s3 + c1 * c3, s1 * s2 * c3 - c1 * s3,
        -s2, c2 * s3, c2 * c3,
    ])
}

fn decompose(r: &Matrix) -> Result<Angles, String> {
    if !r.iter().all(|v| v.is_finite()) {
        return Err("the matrix holds NaN or inf".to_string());
    }
    let scale = r.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    if scale == 0.0 {
        return Err("the zero matrix is not a rotation".to_string());
    }
    // det's sign from the matrix scaled to max-norm 1 (no overflow), then max |R R^T - I|.
    let q: Vec<f64> = r.iter().map(|v| v / scale).collect();
    let det = q[0] * (q[4] * q[8] - q[5] * q[7]) - q[1] * (q[3] * q[8] - q[5] * q[6])
        + q[2] * (q[3] * q[7] - q[4] * q[6]);
    if det < 0.0 {
        return Err("a reflection (det < 0) is not a rotation".to_string());
    }
    let mut dev = 0.0_f64;
    for i in 0..3 {
        for k in i..3 {
            let dot = r[3 * i] * r[3 * k] + r[3 * i + 1] * r[3 * k + 1] + r[3 * i + 2] * r[3 * k + 2];
            dev = dev.max((dot - if i == k { 1.0 } else { 0.0 }).abs());
        }
    }
    if !(dev <= 1e-6) {
        return Err("the matrix is far from orthogonal".to_string());
    }
    // Canonical XYZ entries m_pq of R (ZYX maps onto XYZ with b1 = a1, b2 = a2, b3 = -a3).
    let (m00, m01, m02) = (r[8], r[7], -r[6]);
    let (m10, m11, m12) = (r[5], r[4], -r[3]);
    let (m20, m21, m22) = (-r[2], -r[1], r[0]);
    let h = (0.5 * (m00 * m00 + m01 * m01 + m12 * m12 + m22 * m22)).sqrt();
    let b2 = m02.atan2(h);
    let kappa = 1.0_f64.copysign(m02);
    // (y, x) is a positive multiple of (sin C, cos C), C = b1 + kappa * b3, from O(1) entries.
    let (y, x) = (m21 + kappa * m10, m11 - kappa * m20);
    let (mut by, mut bx) = (-m01, m00); // b3 = atan2(by, bx); at the exact lock b3 = 0 (third angle 0)
    if by == 0.0 && bx == 0.0 {
        bx = 1.0;
    }
    let s = bx.abs().max(by.abs());
    bx /= s;
    by /= s;
    let b3 = by.atan2(bx);
    let kby = kappa * by;
    let b1 = (y * bx - x * kby).atan2(x * bx + y * kby);
    Ok([b1, b2, -b3])
}
