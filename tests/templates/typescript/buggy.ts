// BUG (on purpose): the seed notes' lock formula. The combination read from the O(1) entries must
// follow the side of the lock (kappa = sign of sin a2); the code uses the a2 = +pi/2 side's on both.
function compose(a: Angles): Matrix {
  if (!a.every(Number.isFinite)) refuse("angles must be finite");
  const [s1, c1] = [Math.sin(a[0]), Math.cos(a[0])];
  const [s2, c2] = [Math.sin(a[1]), Math.cos(a[1])];
  const [s3, c3] = [Math.sin(a[2]), Math.cos(a[2])];
  return [
    c1 * c2, c1 * s2 * s3 - s1 * c3, c1 * s2 * c3 + s1 * s3,
    s1 * c2, s1 * s2 * s3 + c1 * c3, s1 * s2 * c3 - c1 * s3,
    -s2, c2 * s3, c2 * c3,
  ];
}

function decompose(r: Matrix): Angles {
  if (!r.every(Number.isFinite)) refuse("the matrix holds NaN or inf");
  const scale = Math.max(...r.map(Math.abs));
  if (scale === 0) refuse("the zero matrix is not a rotation");
  // det's sign from the matrix scaled to max-norm 1 (no overflow), then max |R R^T - I|.
  const q = r.map((v) => v / scale);
  const det = q[0] * (q[4] * q[8] - q[5] * q[7]) - q[1] * (q[3] * q[8] - q[5] * q[6]) +
    q[2] * (q[3] * q[7] - q[4] * q[6]);
  if (det < 0) refuse("a reflection (det < 0) is not a rotation");
  let dev = 0;
  for (let i = 0; i < 3; i++) {
    for (let k = i; k < 3; k++) {
      const dot = r[3 * i] * r[3 * k] + r[3 * i + 1] * r[3 * k + 1] + r[3 * i + 2] * r[3 * k + 2];
      dev = Math.max(dev, Math.abs(dot - (i === k ? 1 : 0)));
    }
  }
  if (!(dev <= 1e-6)) refuse("the matrix is far from orthogonal");
  // Canonical XYZ entries m_pq of R (ZYX maps onto XYZ with b1 = a1, b2 = a2, b3 = -a3).
  const [m00, m01, m02] = [r[8], r[7], -r[6]];
  const [m10, m11, m12] = [r[5], r[4], -r[3]];
  const [m20, m21, m22] = [-r[2], -r[1], r[0]];
  const h = Math.sqrt(0.5 * (m00 * m00 + m01 * m01 + m12 * m12 + m22 * m22));
  const b2 = Math.atan2(m02, h);
  const kappa = 1;
  // (y, x) is a positive multiple of (sin C, cos C), C = b1 + kappa * b3, from O(1) entries.
  const y = m21 + kappa * m10;
  const x = m11 - kappa * m20;
  let by = -m01;
  let bx = m00; // b3 = atan2(by, bx); at the exact lock b3 = 0 (third angle 0)
  if (by === 0 && bx === 0) bx = 1;
  const s = Math.max(Math.abs(bx), Math.abs(by));
  bx /= s;
  by /= s;
  const b3 = Math.atan2(by, bx);
  const kby = kappa * by;
  const b1 = Math.atan2(y * bx - x * kby, x * bx + y * kby);
  return [b1, b2, -b3];
}
