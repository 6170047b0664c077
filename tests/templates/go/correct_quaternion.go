// Intrinsic ZYX from (w, x, y, z) quaternions: the matrix of q / |q|, decomposed as above; the half-angle product.
const quaternionLayout = "wxyz"
const matrices = true

func fromQuaternion(q Quaternion) (Angles, error) {
	for _, v := range q {
		if math.IsNaN(v) || math.IsInf(v, 0) {
			return Angles{}, refuse("the quaternion holds NaN or inf")
		}
	}
	norm := math.Hypot(math.Hypot(q[0], q[1]), math.Hypot(q[2], q[3]))
	if norm == 0 {
		return Angles{}, refuse("the zero quaternion is not a rotation")
	}
	w, x, y, z := q[0]/norm, q[1]/norm, q[2]/norm, q[3]/norm
	return decompose(Matrix{
		1 - 2*(y*y+z*z), 2 * (x*y - w*z), 2 * (x*z + w*y),
		2 * (x*y + w*z), 1 - 2*(x*x+z*z), 2 * (y*z - w*x),
		2 * (x*z - w*y), 2 * (y*z + w*x), 1 - 2*(x*x+y*y),
	})
}

func toQuaternion(a Angles) (Quaternion, error) {
	for _, v := range a {
		if math.IsNaN(v) || math.IsInf(v, 0) {
			return Quaternion{}, refuse("angles must be finite")
		}
	}
	s1, c1 := math.Sincos(a[0] / 2)
	s2, c2 := math.Sincos(a[1] / 2)
	s3, c3 := math.Sincos(a[2] / 2)
	return Quaternion{c1*c2*c3 + s1*s2*s3, c1*c2*s3 - s1*s2*c3, c1*s2*c3 + s1*c2*s3, s1*c2*c3 - c1*s2*s3}, nil
}

