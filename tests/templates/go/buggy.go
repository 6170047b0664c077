// BUG (on purpose): the outer angles in [0, 2 pi) instead of the canonical (-pi, pi].
func compose(a Angles) (Matrix, error) {
	for _, v := range a {
		if math.IsNaN(v) || math.IsInf(v, 0) {
			return Matrix{}, refuse("angles must be finite")
		}
	}
	s1, c1 := math.Sincos(a[0])
	s2, c2 := math.Sincos(a[1])
	s3, c3 := math.Sincos(a[2])
	return Matrix{
		c1 * c2, c1*s2*s3 - s1*c3, c1*s2*c3 + s1*s3,
		s1 * c2, s1*s2*s3 + c1*c3, s1*s2*c3 - c1*s3,
		-s2, c2 * s3, c2 * c3,
	}, nil
}

func decompose(r Matrix) (Angles, error) {
	scale := 0.0
	for _, v := range r {
		if math.IsNaN(v) || math.IsInf(v, 0) {
			return Angles{}, refuse("the matrix holds NaN or inf")
		}
		scale = math.Max(scale, math.Abs(v))
	}
	if scale == 0 {
		return Angles{}, refuse("the zero matrix is not a rotation")
	}
	// det's sign from the matrix scaled to max-norm 1 (no overflow), then max |R R^T - I|.
	var q Matrix
	for k, v := range r {
		q[k] = v / scale
	}
	det := q[0]*(q[4]*q[8]-q[5]*q[7]) - q[1]*(q[3]*q[8]-q[5]*q[6]) + q[2]*(q[3]*q[7]-q[4]*q[6])
	if det < 0 {
		return Angles{}, refuse("a reflection (det < 0) is not a rotation")
	}
	dev := 0.0
	for i := 0; i < 3; i++ {
		for k := i; k < 3; k++ {
			dot := r[3*i]*r[3*k] + r[3*i+1]*r[3*k+1] + r[3*i+2]*r[3*k+2]
			if i == k {
				dot--
			}
			dev = math.Max(dev, math.Abs(dot))
		}
	}
	if !(dev <= 1e-6) {
		return Angles{}, refuse("the matrix is far from orthogonal")
	}
	// Canonical XYZ entries m_pq of R (ZYX maps onto XYZ with b1 = a1, b2 = a2, b3 = -a3).
	m00, m01, m02 := r[8], r[7], -r[6]
	m10, m11, m12 := r[5], r[4], -r[3]
	m20, m21, m22 := -r[2], -r[1], r[0]
	h := math.Sqrt(0.5 * (m00*m00 + m01*m01 + m12*m12 + m22*m22))
	b2 := math.Atan2(m02, h)
	kappa := math.Copysign(1, m02)
	// (y, x) is a positive multiple of (sin C, cos C), C = b1 + kappa * b3, from O(1) entries.
	y, x := m21+kappa*m10, m11-kappa*m20
	by, bx := -m01, m00 // b3 = atan2(by, bx); at the exact lock b3 = 0 (third angle 0)
	if by == 0 && bx == 0 {
		bx = 1
	}
	s := math.Max(math.Abs(bx), math.Abs(by))
	bx /= s
	by /= s
	b3 := math.Atan2(by, bx)
	kby := kappa * by
	b1 := math.Atan2(y*bx-x*kby, x*bx+y*kby)
	a3 := -b3
	if b1 < 0 {
		b1 += 2 * math.Pi
	}
	if a3 < 0 {
		a3 += 2 * math.Pi
	}
	return Angles{b1, b2, a3}, nil
}

