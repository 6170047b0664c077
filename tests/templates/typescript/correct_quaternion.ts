// Intrinsic ZYX from (w, x, y, z) quaternions: the matrix of q / |q|, decomposed as above; the half-angle product.
const QUATERNION_LAYOUT: "" | "wxyz" | "xyzw" = "wxyz";
const MATRICES: boolean = true;

function fromQuaternion(q: Quaternion): Angles {
  if (!q.every(Number.isFinite)) refuse("the quaternion holds NaN or inf");
  const norm = Math.hypot(...q);
  if (norm === 0) refuse("the zero quaternion is not a rotation");
  const [w, x, y, z] = q.map((v) => v / norm);
  return decompose([
    1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
    2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
    2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y),
  ]);
}

function toQuaternion(a: Angles): Quaternion {
  if (!a.every(Number.isFinite)) refuse("angles must be finite");
  const [c1, c2, c3] = a.map((v) => Math.cos(v / 2));
  const [s1, s2, s3] = a.map((v) => Math.sin(v / 2));
  return [c1 * c2 * c3 + s1 * s2 * s3, c1 * c2 * s3 - s1 * s2 * c3, c1 * s2 * c3 + s1 * c2 * s3,
    s1 * c2 * c3 - c1 * s2 * s3];
}
