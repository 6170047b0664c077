// Intrinsic ZYX, R = Rz(a1) Ry(a2) Rx(a3): eulerlab's threshold-free algorithm (src/eulerlab/_kernels.py).
static Matrix compose(const Angles& a) {
  for (double v : a)
    if (!std::isfinite(v)) refuse("angles must be finite");
  double s1 = std::sin(a[0]), c1 = std::cos(a[0]);
  double s2 = std::sin(a[1]), c2 = std::cos(a[1]);
  double s3 = std::sin(a[2]), c3 = std::cos(a[2]);
  return {c1 * c2, c1 * s2 * s3 - s1 * c3, c1 * s2 * c3 + s1 * s3,
          s1 * c2, s1 * s2 * s3 + c1 * c3, s1 * s2 * c3 - c1 * s3,
          -s2,     c2 * s3,                c2 * c3};
}

static Angles decompose(const Matrix& r) {
  double scale = 0;
  for (double v : r) {
    if (!std::isfinite(v)) refuse("the matrix holds NaN or inf");
    scale = std::fmax(scale, std::fabs(v));
  }
  if (scale == 0) refuse("the zero matrix is not a rotation");
  // det's sign from the matrix scaled to max-norm 1 (no overflow), then max |R R^T - I|.
  double q[9];
  for (int k = 0; k < 9; k++) q[k] = r[k] / scale;
  double det = q[0] * (q[4] * q[8] - q[5] * q[7]) - q[1] * (q[3] * q[8] - q[5] * q[6]) +
               q[2] * (q[3] * q[7] - q[4] * q[6]);
  if (det < 0) refuse("a reflection (det < 0) is not a rotation");
  double dev = 0;
  for (int i = 0; i < 3; i++)
    for (int k = i; k < 3; k++) {
      double dot = r[3 * i] * r[3 * k] + r[3 * i + 1] * r[3 * k + 1] + r[3 * i + 2] * r[3 * k + 2];
      dev = std::fmax(dev, std::fabs(dot - (i == k ? 1.0 : 0.0)));
    }
  if (!(dev <= 1e-6)) refuse("the matrix is far from orthogonal");
  // Canonical XYZ entries m_pq of R (ZYX maps onto XYZ with b1 = a1, b2 = a2, b3 = -a3).
  double m00 = r[8], m01 = r[7], m02 = -r[6];
  double m10 = r[5], m11 = r[4], m12 = -r[3];
  double m20 = -r[2], m21 = -r[1], m22 = r[0];
  double h = std::sqrt(0.5 * (m00 * m00 + m01 * m01 + m12 * m12 + m22 * m22));
  double b2 = std::atan2(m02, h);
  double kappa = std::copysign(1.0, m02);
  // (y, x) is a positive multiple of (sin C, cos C), C = b1 + kappa * b3, from O(1) entries.
  double y = m21 + kappa * m10, x = m11 - kappa * m20;
  double by = -m01, bx = m00;  // b3 = atan2(by, bx); at the exact lock b3 = 0 (third angle 0)
  if (by == 0 && bx == 0) bx = 1;
  double s = std::fmax(std::fabs(bx), std::fabs(by));
  bx /= s;
  by /= s;
  double b3 = std::atan2(by, bx);
  double kby = kappa * by;
  double b1 = std::atan2(y * bx - x * kby, x * bx + y * kby);
  return {b1, b2, -b3};
}
