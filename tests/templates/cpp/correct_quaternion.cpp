// Intrinsic ZYX from (x, y, z, w) quaternions: the matrix of q / |q|, decomposed as above; the half-angle product.
constexpr std::string_view kQuaternionLayout = "xyzw";
constexpr bool kMatrices = true;

static Angles from_quaternion(const Quaternion& q) {
  for (double v : q)
    if (!std::isfinite(v)) refuse("the quaternion holds NaN or inf");
  double norm = std::hypot(std::hypot(q[0], q[1]), std::hypot(q[2], q[3]));
  if (norm == 0) refuse("the zero quaternion is not a rotation");
  double x = q[0] / norm, y = q[1] / norm, z = q[2] / norm, w = q[3] / norm;
  return decompose({
      1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
      2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
      2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y),
  });
}

static Quaternion to_quaternion(const Angles& a) {
  for (double v : a)
    if (!std::isfinite(v)) refuse("angles must be finite");
  double s1 = std::sin(a[0] / 2), c1 = std::cos(a[0] / 2);
  double s2 = std::sin(a[1] / 2), c2 = std::cos(a[1] / 2);
  double s3 = std::sin(a[2] / 2), c3 = std::cos(a[2] / 2);
  return {c1 * c2 * s3 - s1 * s2 * c3, c1 * s2 * c3 + s1 * c2 * s3, s1 * c2 * c3 - c1 * s2 * s3,
          c1 * c2 * c3 + s1 * s2 * s3};
}
