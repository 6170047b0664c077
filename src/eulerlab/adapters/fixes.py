"""Verified implementations to take home: eulerlab's threshold-free algorithm written out in a
target's language (Python, C, C++, Rust, Java, Go, JavaScript, TypeScript), for its convention and
in its calling convention (``eulerlab fix``).

The algorithm is :mod:`eulerlab._kernels`' with the convention resolved: a three-axis sequence maps
onto the canonical ``XYZ`` (Tait–Bryan) or ``XYX`` (proper Euler) by a permutation of the axes and
signs (:func:`eulerlab._kernels.canonical`), so every matrix entry the kernel reads is one entry of
R, perhaps negated, and every entry compose writes is one product of sines and cosines. :func:`plan`
resolves those once per convention into expressions that are the same text in every language
(``c1 * s3 + s1 * s2 * c3``); the writers add each language's plumbing. Python is a module
(:func:`write_python`) and C a library source (:func:`write_c`); for the other languages the fix is
the template of :mod:`eulerlab.adapters.templates` with its marked region filled
(:func:`template_body`: one text per language, with slots for the convention's statements, which
:func:`_statements` declares in the language's way):

* the input checks of eulerlab's own functions: a row with NaN or inf, a reflection (det < 0) or a
  matrix off orthonormal by more than 1e-6 gives NaN angles (a batch never fails for one row), a
  non-finite angle gives a NaN matrix (a template's program refuses such a row, saying why); inputs
  are never written to;
* the unit (degrees converted at the boundary; in Python the sines of multiples of 90 degrees exact) and the
  shape (one row per call, or batches of rows).

The statements are :func:`eulerlab._kernels.decompose_angles`' (lock policy ``"third"``) and
``compose_entries``' written out as text, a second copy of the algorithm by necessity: every
convention's fix, in every form, is checked against the whole catalogue (``tests/test_fix.py``), so
a change to one that the other does not follow fails there.

Three-axis conventions only (the 24 sequences): a one- or two-axis target is refused, naming them.
"""

from __future__ import annotations

import re
import string
import textwrap
from dataclasses import dataclass, field, replace

from .._kernels import canonical
from ..conventions import Convention, convention
from ..targets import QUATERNION_LAYOUTS

__all__ = ["LANGUAGES", "TEMPLATE_LANGUAGES", "Plan", "c_symbol", "language_name", "plan", "template_body", "write_c",
           "write_python"]

#: the languages a fix is written in
LANGUAGES = ("python", "c", "cpp", "rust", "java", "go", "javascript", "typescript")


@dataclass(frozen=True, kw_only=True)
class Plan:
    """eulerlab's algorithm for one convention, resolved into expressions.

    Attributes:
        seq: the convention.
        compose: the nine entries of R, row-major, in ``s1, c1, s2, c2, s3, c3`` (the sines and
            cosines of the angles in the canonical order, see ``angles``).
        negate_third: the canonical third angle is minus the argument's (an odd Tait–Bryan triple).
        entries: the canonical entries ``m00 .. m22`` as signed entries ``r00 .. r22`` of R.
        proper: a proper Euler sequence (canonical ``XYX``), else Tait–Bryan (``XYZ``).
        intrinsic: an intrinsic sequence; else extrinsic, whose angles run in reverse canonical order.
    """

    seq: str
    compose: tuple[str, ...]
    negate_third: bool
    entries: dict[str, str]
    proper: bool
    intrinsic: bool

    @property
    def angles(self) -> tuple[int, int, int]:
        """Which argument angle feeds ``s1/c1``, ``s2/c2``, ``s3/c3`` (0-based)."""
        return (0, 1, 2) if self.intrinsic else (2, 1, 0)

    @property
    def out(self) -> tuple[str, str, str]:
        """Which canonical angle (``b1``, ``b2``, ``b3``) is each output angle, in argument order."""
        return ("b1", "b2", "b3") if self.intrinsic else ("b3", "b2", "b1")

    @property
    def lock_on_third(self) -> bool:
        """The base angle read at the lock is ``b3`` (the argument order's last angle is 0 at the exact
        lock: lock policy ``"third"``), else ``b1``."""
        return self.intrinsic


def plan(seq: str | Convention) -> Plan:
    """Resolve eulerlab's compose and decompose for the three-axis ``seq``.

    Args:
        seq: one of the 24 three-axis sequences (``"ZYX"``, ``"xyz"``, ``"ZXZ"``, ...).

    Returns:
        The :class:`Plan`.

    Raises:
        ValueError: not a three-axis sequence (naming it).

    Examples:
        >>> from eulerlab.adapters.fixes import plan
        >>> p = plan("ZYX")
        >>> p.compose[6], p.entries["m02"]
        ('-(s2)', '-r20')
    """
    conv = convention(seq)
    if conv.n_axes != 3:
        raise ValueError(f"eulerlab fix writes three-axis conventions; {conv.seq!r} has {conv.n_axes} axes")
    perm, signs, eps = canonical(conv)
    if conv.is_proper:  # XYX, as in _kernels.compose_entries
        m = [["c2", "s2 * s3", "s2 * c3"],
             ["s1 * s2", "c1 * c3 - s1 * c2 * s3", "-c1 * s3 - s1 * c2 * c3"],
             ["-c1 * s2", "s1 * c3 + c1 * c2 * s3", "c1 * c2 * c3 - s1 * s3"]]
    else:  # XYZ, with b3 = eps * a3
        m = [["c2 * c3", "-c2 * s3", "s2"],
             ["c1 * s3 + s1 * s2 * c3", "c1 * c3 - s1 * s2 * s3", "-s1 * c2"],
             ["s1 * s3 - c1 * s2 * c3", "s1 * c3 + c1 * s2 * s3", "c1 * c2"]]
    inv = [perm.index(r) for r in range(3)]
    compose = tuple(_sign(m[inv[r]][inv[c]], signs[inv[r]] * signs[inv[c]]) for r in range(3) for c in range(3))
    entries = {f"m{p}{q}": ("-" if signs[p] * signs[q] < 0 else "") + f"r{perm[p]}{perm[q]}"
               for p in range(3) for q in range(3)}
    return Plan(seq=conv.seq, compose=compose, negate_third=not conv.is_proper and eps < 0, entries=entries,
                proper=conv.is_proper, intrinsic=conv.intrinsic)


def _sign(expr: str, sign: int) -> str:
    return expr if sign > 0 else f"-({expr})"


def _decompose_body(p: Plan) -> list[str]:
    """The decomposition's statements from the canonical entries on (language-neutral but for the
    ``atan2``, ``sqrt``, ``copysign``, ``fmax``, ``fabs`` names, which each writer maps or defines)."""
    if p.proper:
        lines = ["h = sqrt(0.5 * (m01 * m01 + m02 * m02 + m10 * m10 + m20 * m20))",
                 "b2 = atan2(h, m00)", "kappa = copysign(1.0, m00)",
                 "y = m21 - kappa * m12", "x = m11 + kappa * m22"]
        base3, base1 = ("m01", "m02"), ("m10", "-m20")
    else:
        lines = ["h = sqrt(0.5 * (m00 * m00 + m01 * m01 + m12 * m12 + m22 * m22))",
                 "b2 = atan2(m02, h)", "kappa = copysign(1.0, m02)",
                 "y = m21 + kappa * m10", "x = m11 - kappa * m20"]
        base3, base1 = ("-m01", "m00"), ("-m12", "m22")
    by, bx = base3 if p.lock_on_third else base1
    lines += [f"by = {by}", f"bx = {bx}", "bx = bx + LOCKED(by, bx)",  # the base angle is 0 at the exact lock
              "scale = fmax(fabs(bx), fabs(by))", "bx = bx / scale", "by = by / scale", "base = atan2(by, bx)"]
    if p.lock_on_third:
        lines += ["b3 = base", "kby = kappa * by", "b1 = atan2(y * bx - x * kby, x * bx + y * kby)"]
    else:
        lines += ["b1 = base", "b3 = kappa * atan2(y * bx - x * by, x * bx + y * by)"]
    if p.negate_third:
        lines.append("b3 = -b3")
    return lines


# --------------------------------------------------------------------------------------- Python
def write_python(seq: str | Convention, *, degrees: bool = False, batched: bool = True, source: str = "",
                 quaternion_layout: str | None = None) -> str:
    """A self-contained Python module (numpy only) implementing ``seq`` with eulerlab's algorithm, in
    the calling convention of eulerlab's Python targets: ``convention``, ``degrees``, ``batched``,
    ``compose(angles)`` and ``decompose(matrix)`` (one row per call, or (n, ...) batches), and with a
    ``quaternion_layout`` also ``from_quaternion(q)`` and ``to_quaternion(angles)``.

    Args:
        seq: the three-axis convention.
        degrees: angles in and out in degrees.
        batched: the functions take (n, 3) angles / (n, 3, 3) matrices (else one row).
        source: the target it replaces, named in the docstring.
        quaternion_layout: ``"wxyz"`` or ``"xyzw"``: the replaced target's quaternion functions'
            order of components, for the module to offer them too (None: it offers none).

    Returns:
        The module's source text.

    Raises:
        ValueError: not a three-axis sequence, or an unknown quaternion layout.

    Examples:
        >>> from eulerlab.adapters.fixes import write_python
        >>> "def decompose(" in write_python("ZYX")
        True
        >>> "def from_quaternion(" in write_python("ZYX", quaternion_layout="wxyz")
        True
    """
    if quaternion_layout is not None and quaternion_layout not in QUATERNION_LAYOUTS:
        raise ValueError(f"unknown quaternion layout {quaternion_layout!r}; expected one of "
                         f"{', '.join(QUATERNION_LAYOUTS)}")
    p = plan(seq)
    unpack = "\n".join(f"    {n} = r[:, {n[1]}, {n[2]}]" for n in (f"r{i}{j}" for i in range(3) for j in range(3)))
    entries = "\n".join(f"    {k} = {v}" for k, v in p.entries.items())
    body = "\n".join("    " + line.replace("LOCKED(by, bx)", "((by == 0) & (bx == 0))")
                     for line in _decompose_body(p))
    trig = "\n".join(f"    s{k + 1}, c{k + 1} = _sincos(a[:, {i}])" for k, i in enumerate(p.angles))
    flip = "    s3 = -s3\n" if p.negate_third else ""
    rows = ",\n".join("        [" + ", ".join(p.compose[3 * r: 3 * r + 3]) + "]" for r in range(3))
    made_from = f" It replaces {source}." if source else ""
    kind = "proper Euler" if p.proper else "Tait-Bryan"
    intrinsic = "intrinsic" if p.intrinsic else "extrinsic"
    to_degrees = "    out = np.degrees(out)\n" if degrees else ""
    unit = ", angles in degrees" if degrees else ""
    shape = " for batches of rows" if batched else ", one row per call"
    sincos = "return np.sin(a), np.cos(a)" if not degrees else _DEGREES_SINCOS
    quaternions = "" if quaternion_layout is None else _python_quaternions(p, quaternion_layout)
    offers = "" if quaternion_layout is None else (
        f"\nfrom_quaternion(q) -> angles and to_quaternion(angles) -> q, q as {tuple(quaternion_layout)}\n"
        "(Hamilton's; a q that is not unit stands for q / |q|, a zero or non-finite one gives NaN angles).")
    return f'''"""{intrinsic} {p.seq} ({kind}): eulerlab's threshold-free algorithm, written by
``eulerlab fix``{unit}.{made_from}

compose(angles) -> R and decompose(R) -> angles{shape}.{offers}
decompose reads the middle angle with atan2 of a sine and a hypot, and the outer angles from O(1)
entries, so it stays within a few ulps at every distance from the gimbal lock, where the last angle
is set to 0; its angles lie in the canonical box. A row with NaN or inf, a reflection, or a matrix
off orthonormal by more than 1e-6 gives NaN angles; inputs are never written to.

Check it: eulerlab check THIS_FILE
"""

import numpy as np

convention = {p.seq!r}
degrees = {degrees!r}
batched = {batched!r}


def _sincos(a):
    {sincos}


def compose(angles):
    a = np.array(angles, dtype=np.float64)
    single = a.ndim == 1
    a = a.reshape(-1, 3)
{trig}
{flip}    r = np.array([
{rows},
    ])
    r = np.moveaxis(r, -1, 0)
    r[~np.isfinite(a).all(axis=1)] = np.nan  # angles must be finite
    return r[0] if single else r


def decompose(matrix):
    r = np.array(matrix, dtype=np.float64)
    single = r.ndim == 2
    r = r.reshape(-1, 3, 3)
    bad = ~_rotation(r)
    r = np.where(bad[:, None, None], np.eye(3), r)
{unpack}
{entries}
{body}
    out = np.stack([{", ".join(p.out)}], axis=-1)
    out[bad] = np.nan  # not a rotation: NaN, as eulerlab's decompose(invalid="nan")
{to_degrees}    return out[0] if single else out


def _rotation(r):
    """Per row: finite, det > 0 and max |R R^T - I| <= 1e-6."""
    finite = np.isfinite(r).all(axis=(1, 2))
    q = np.where(finite[:, None, None], r, np.eye(3))
    scale = np.max(np.abs(q), axis=(1, 2))
    det = np.linalg.det(q / np.where(scale > 0, scale, 1.0)[:, None, None])
    dev = np.max(np.abs(q @ np.swapaxes(q, 1, 2) - np.eye(3)), axis=(1, 2))
    return finite & (scale > 0) & (det > 0) & (dev <= 1e-6)
{quaternions}

atan2, sqrt, copysign, fmax, fabs = np.arctan2, np.sqrt, np.copysign, np.maximum, np.abs
'''


def _python_quaternions(p: Plan, layout: str) -> str:
    """``from_quaternion`` and ``to_quaternion`` of :func:`write_python`'s module, ``layout`` their order.

    from_quaternion: the matrix of q / |q| (q first scaled by its largest component, so that no norm
    overflows or underflows), decomposed by the module's own ``decompose``. to_quaternion: the
    product of the three axis quaternions (cos(a/2), sin(a/2) about the axis), in the order the
    rotations compose: R = R1(a1) R2(a2) R3(a3) intrinsic is q1 q2 q3; extrinsic R3 R2 R1 is q3 q2 q1.
    """
    w, x, y, z = (layout.index(c) for c in "wxyz")  # where each component is in a row
    identity = [1.0 if c == "w" else 0.0 for c in layout]
    axes = ["xyz".index(c) for c in p.seq.lower()]
    factors = list(enumerate(axes)) if p.intrinsic else list(enumerate(axes))[::-1]
    product = "\n".join(f"    q = _times(q, {axis}, s{k + 1}, c{k + 1})" for k, axis in factors)
    return f'''

quaternion_layout = {layout!r}


def from_quaternion(quaternion):
    q = np.array(quaternion, dtype=np.float64)
    single = q.ndim == 1
    q = q.reshape(-1, 4)
    finite = np.isfinite(q).all(axis=1)
    big = np.max(np.abs(np.where(finite[:, None], q, 0.0)), axis=1)
    bad = ~finite | (big == 0)
    q = np.where(bad[:, None], {identity}, q)
    q = q / np.where(bad, 1.0, big)[:, None]
    q = q / np.sqrt(np.sum(q * q, axis=1))[:, None]
    w, x, y, z = q[:, {w}], q[:, {x}], q[:, {y}], q[:, {z}]
    r = np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], axis=-1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], axis=-1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=-1),
    ], axis=-2)
    out = np.array(decompose(r), dtype=np.float64).reshape(-1, 3)
    out[bad] = np.nan  # zero or not finite: no rotation
    return out[0] if single else out


def _times(q, axis, s, c):
    """q (n, 4) as (w, x, y, z) times the quaternions (c, s about axis) of half-angle cosines c and sines s."""
    e = np.zeros((len(c), 4))
    e[:, 0], e[:, 1 + axis] = c, s
    w1, x1, y1, z1 = q.T
    w2, x2, y2, z2 = e.T
    return np.stack([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2], axis=-1)


def to_quaternion(angles):
    a = np.array(angles, dtype=np.float64)
    single = a.ndim == 1
    a = a.reshape(-1, 3)
    s1, c1 = _sincos(a[:, 0] / 2)
    s2, c2 = _sincos(a[:, 1] / 2)
    s3, c3 = _sincos(a[:, 2] / 2)
    q = np.tile([1.0, 0.0, 0.0, 0.0], (len(a), 1))
{product}
    w, x, y, z = q.T
    q = np.stack([{", ".join(layout)}], axis=-1)
    q[~np.isfinite(a).all(axis=1)] = np.nan  # angles must be finite
    return q[0] if single else q'''


_DEGREES_SINCOS = textwrap.dedent('''\
    """sin and cos of angles in degrees, the quadrant reduced exactly (cos(90 deg) == 0)."""
        q = np.round(a / 90.0)
        r = (a - 90.0 * q) * (np.pi / 180.0)
        s, c = np.sin(r), np.cos(r)
        k = q % 4
        return (np.select([k == 0, k == 1, k == 2], [s, c, -s], -c),
                np.select([k == 0, k == 1, k == 2], [c, -s, -c], s))''')


# -------------------------------------------------------------------------------------------- C
def write_c(seq: str | Convention, *, degrees: bool = False, batched: bool = False, compose: str = "compose",
            decompose: str = "decompose", source: str = "") -> str:
    """A C source file (C99, libm) exporting ``compose`` and ``decompose`` (the symbols named) with
    eulerlab's algorithm for ``seq``, in the C ABI ``eulerlab check lib:`` calls: one row per call
    (``void f(const double *in, double *out)``) or, ``batched``, ``n`` rows (``..., size_t n``);
    matrices row-major, a refused row all NaN.

    Args:
        seq: the three-axis convention.
        degrees: angles in and out in degrees.
        batched: the functions take ``size_t n`` rows.
        compose: the compose symbol.
        decompose: the decompose symbol.
        source: the target it replaces, named in the header comment.

    Returns:
        The source text.

    Raises:
        ValueError: not a three-axis sequence, or a symbol that is not a C identifier.

    Examples:
        >>> from eulerlab.adapters.fixes import write_c
        >>> "void decompose(const double *in, double *out)" in write_c("ZYX")
        True
    """
    for name in (compose, decompose):
        c_symbol(name)
    p = plan(seq)
    deg_in = "    for (int k = 0; k < 3; k++) a[k] = in[k] * (M_PI / 180.0);\n" if degrees else \
        "    for (int k = 0; k < 3; k++) a[k] = in[k];\n"
    deg_out = "    for (int k = 0; k < 3; k++) out[k] = a[k] * (180.0 / M_PI);\n" if degrees else \
        "    for (int k = 0; k < 3; k++) out[k] = a[k];\n"
    trig = "\n".join(f"    double s{k + 1} = sin(a[{i}]), c{k + 1} = cos(a[{i}]);" for k, i in enumerate(p.angles))
    flip = "    s3 = -s3;\n" if p.negate_third else ""
    body = "\n".join("    " + line for line in _statements(_decompose_statements(p), _C))
    rows = "\n".join(f"    out[{k}] = {e};" for k, e in enumerate(p.compose))
    made_from = f" It replaces {source}." if source else ""
    if batched:
        exports = (f"EULERLAB_EXPORT void {compose}(const double *in, double *out, size_t n) {{\n"
                   f"    for (size_t i = 0; i < n; i++) compose_row(in + 3 * i, out + 9 * i);\n}}\n\n"
                   f"EULERLAB_EXPORT void {decompose}(const double *in, double *out, size_t n) {{\n"
                   f"    for (size_t i = 0; i < n; i++) decompose_row(in + 9 * i, out + 3 * i);\n}}\n")
        check = f"--batched --compose {compose} --decompose {decompose}"
    else:
        exports = (f"EULERLAB_EXPORT void {compose}(const double *in, double *out) {{ compose_row(in, out); }}\n\n"
                   f"EULERLAB_EXPORT void {decompose}(const double *in, double *out) {{ decompose_row(in, out); }}\n")
        check = f"--compose {compose} --decompose {decompose}"
    unit = ", angles in degrees" if degrees else ""
    return f'''/* {p.seq}: eulerlab's threshold-free algorithm, written by `eulerlab fix`{unit}.{made_from}
 *
 * decompose reads the middle angle with atan2 of a sine and a hypot, and the outer angles from O(1)
 * entries: within a few ulps at every distance from the gimbal lock (where the last angle is 0),
 * angles in the canonical box. A row with NaN or inf, a reflection or a matrix off orthonormal by
 * more than 1e-6 gives NaN angles; a non-finite angle a NaN matrix. Matrices are row-major.
 *
 *   build:  cc -O2 -shared -fPIC -o libfixed.so THIS_FILE -lm
 *   check:  eulerlab check lib:./libfixed.so --seq {p.seq}{" --target-degrees" if degrees else ""} {check}
 */
#include <math.h>
#include <stddef.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
#if defined(_WIN32)
#define EULERLAB_EXPORT __declspec(dllexport)
#else
#define EULERLAB_EXPORT __attribute__((visibility("default")))
#endif

static void refuse(double *out, size_t n) {{
    for (size_t i = 0; i < n; i++) out[i] = NAN;
}}

static void compose_row(const double *in, double *out) {{
    double a[3];
{deg_in}    for (int k = 0; k < 3; k++) {{
        if (!isfinite(a[k])) {{
            refuse(out, 9);
            return;
        }}
    }}
{trig}
{flip}{rows}
}}

/* Finite, det > 0 and max |R R^T - I| <= 1e-6. */
static int is_rotation(const double *r) {{
    double scale = 0;
    for (int k = 0; k < 9; k++) {{
        if (!isfinite(r[k])) return 0;
        scale = fmax(scale, fabs(r[k]));
    }}
    if (scale == 0) return 0;
    double q[9];
    for (int k = 0; k < 9; k++) q[k] = r[k] / scale;
    double det = q[0] * (q[4] * q[8] - q[5] * q[7]) - q[1] * (q[3] * q[8] - q[5] * q[6]) +
                 q[2] * (q[3] * q[7] - q[4] * q[6]);
    double dev = 0;
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++) {{
            double dot = r[3 * i] * r[3 * k] + r[3 * i + 1] * r[3 * k + 1] + r[3 * i + 2] * r[3 * k + 2];
            dev = fmax(dev, fabs(dot - (i == k ? 1.0 : 0.0)));
        }}
    return det > 0 && dev <= 1e-6;
}}

static void decompose_row(const double *r, double *out) {{
    if (!is_rotation(r)) {{
        refuse(out, 3);
        return;
    }}
{body}
    double a[3] = {{{", ".join(p.out)}}};
{deg_out}}}

{exports}'''


# ------------------------------------------------------------------------- the template languages
@dataclass(frozen=True, kw_only=True)
class _Statements:
    """How a C-like language writes the neutral statements (formats of ``{name}`` and ``{expr}``)."""

    declare: str  #: a name's first assignment: ``"double {name} = {expr};"``
    declare_reassigned: str  #: the first assignment of a name assigned again (Rust's ``let mut``)
    assign: str  #: a later assignment
    locked: str  #: ``LOCKED(by, bx)``: 1 at the exact lock (by and bx both 0), else 0
    #: the language's names of ``atan2``, ``sqrt``, ``copysign``, ``fmax``, ``fabs`` (a name not
    #: listed is defined by the text around the statements)
    functions: dict[str, str] = field(default_factory=dict)


@dataclass(frozen=True, kw_only=True)
class _Language:
    """One template language's text of the marked region (:func:`template_body`).

    ``region`` is a :class:`string.Template` with the slots ``$title`` (the comment line naming the
    convention), ``$radians`` (``a``, the angles in radians), ``$trig`` (the sines and
    cosines), ``$rows`` (the nine entries of R, three a line), ``$steps`` (decompose from the
    unpacked entries of R on) and ``$out`` (the three angles, in argument order and in the unit),
    and any slot of ``extra``; it holds the input checks and the refusals in the template's way.
    """

    name: str  #: the language's name in messages ("C++")
    region: str
    statements: _Statements
    trig: str  #: the ``k``-th sine and cosine of angle ``a[i]`` (``{neg}``: ``-`` on the sine, or nothing)
    radians: str  #: ``a``, the angles in radians, where ``angles`` are
    from_degrees: str  #: ``a``, the angles in radians, from ``angles`` in degrees
    to_degrees: str  #: the output angle ``{x}`` in degrees
    indent: str  #: the indentation of a function's body
    step: str  #: one more level of indentation
    extra: dict[str, str] = field(default_factory=dict)


#: the math functions the neutral statements call (libm's names)
_MATH = ("atan2", "sqrt", "copysign", "fmax", "fabs")
_FUNCTION = re.compile(rf"\b({'|'.join(_MATH)})\(")
#: C's statements (C++ and Java rename the math functions)
_C = _Statements(declare="double {name} = {expr};", declare_reassigned="double {name} = {expr};",
                 assign="{name} = {expr};", locked="((by == 0 && bx == 0) ? 1.0 : 0.0)")

_CPP_REGION = '''\
// $title
static Matrix compose(const Angles& angles) {
  for (double v : angles)
    if (!std::isfinite(v)) refuse("angles must be finite");
$radians
$trig
  return {
$rows
  };
}

static Angles decompose(const Matrix& r) {
  double top = 0;
  for (double v : r) {
    if (!std::isfinite(v)) refuse("the matrix holds NaN or inf");
    top = std::fmax(top, std::fabs(v));
  }
  if (top == 0) refuse("the zero matrix is not a rotation");
  double q[9];  // det's sign from the matrix at max-norm 1 (no overflow)
  for (int k = 0; k < 9; k++) q[k] = r[k] / top;
  const double det = q[0] * (q[4] * q[8] - q[5] * q[7]) - q[1] * (q[3] * q[8] - q[5] * q[6]) +
                     q[2] * (q[3] * q[7] - q[4] * q[6]);
  if (det < 0) refuse("a reflection (det < 0) is not a rotation");
  double dev = 0;
  for (int i = 0; i < 3; i++)
    for (int k = i; k < 3; k++) {
      const double dot = r[3 * i] * r[3 * k] + r[3 * i + 1] * r[3 * k + 1] + r[3 * i + 2] * r[3 * k + 2];
      dev = std::fmax(dev, std::fabs(dot - (i == k ? 1.0 : 0.0)));
    }
  if (!(dev <= 1e-6)) refuse("the matrix is far from orthogonal");
$steps
  return {$out};
}
'''

_RUST_REGION = '''\
// $title
// libm's names, for the statements of decompose.
fn atan2(y: f64, x: f64) -> f64 { y.atan2(x) }
fn sqrt(v: f64) -> f64 { v.sqrt() }
fn copysign(magnitude: f64, sign: f64) -> f64 { magnitude.copysign(sign) }
fn fmax(a: f64, b: f64) -> f64 { a.max(b) }
fn fabs(v: f64) -> f64 { v.abs() }

fn compose(angles: &Angles) -> Result<Matrix, String> {
    if !angles.iter().all(|v| v.is_finite()) {
        return Err("angles must be finite".to_string());
    }
$radians
$trig
    Ok([
$rows
    ])
}

fn decompose(r: &Matrix) -> Result<Angles, String> {
    if !r.iter().all(|v| v.is_finite()) {
        return Err("the matrix holds NaN or inf".to_string());
    }
    let top = r.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    if top == 0.0 {
        return Err("the zero matrix is not a rotation".to_string());
    }
    let q = r.map(|v| v / top); // det's sign from the matrix at max-norm 1 (no overflow)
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
$steps
    Ok([$out])
}
'''

_JAVA_REGION = '''\
    // $title
    static double[] compose(double[] angles) {
        for (double v : angles) {
            if (!Double.isFinite(v)) {
                throw refuse("angles must be finite");
            }
        }
$radians
$trig
        return new double[] {
$rows
        };
    }

    static double[] decompose(double[] r) {
        double top = 0;
        for (double v : r) {
            if (!Double.isFinite(v)) {
                throw refuse("the matrix holds NaN or inf");
            }
            top = Math.max(top, Math.abs(v));
        }
        if (top == 0) {
            throw refuse("the zero matrix is not a rotation");
        }
        double[] q = new double[9]; // det's sign from the matrix at max-norm 1 (no overflow)
        for (int k = 0; k < 9; k++) {
            q[k] = r[k] / top;
        }
        double det = q[0] * (q[4] * q[8] - q[5] * q[7]) - q[1] * (q[3] * q[8] - q[5] * q[6])
                + q[2] * (q[3] * q[7] - q[4] * q[6]);
        if (det < 0) {
            throw refuse("a reflection (det < 0) is not a rotation");
        }
        double dev = 0;
        for (int i = 0; i < 3; i++) {
            for (int k = i; k < 3; k++) {
                double dot = r[3 * i] * r[3 * k] + r[3 * i + 1] * r[3 * k + 1] + r[3 * i + 2] * r[3 * k + 2];
                dev = Math.max(dev, Math.abs(dot - (i == k ? 1.0 : 0.0)));
            }
        }
        if (!(dev <= 1e-6)) {
            throw refuse("the matrix is far from orthogonal");
        }
$steps
        return new double[] {$out};
    }
'''

_GO_REGION = '''\
// $title
func compose(angles Angles) (Matrix, error) {
	for _, v := range angles {
		if math.IsNaN(v) || math.IsInf(v, 0) {
			return Matrix{}, refuse("angles must be finite")
		}
	}
$radians
$trig
	return Matrix{
$rows
	}, nil
}

// atLock is 1 at the exact lock (by and bx both 0, where the base angle is 0), else 0.
func atLock(by, bx float64) float64 {
	if by == 0 && bx == 0 {
		return 1
	}
	return 0
}

func decompose(r Matrix) (Angles, error) {
	top := 0.0
	for _, v := range r {
		if math.IsNaN(v) || math.IsInf(v, 0) {
			return Angles{}, refuse("the matrix holds NaN or inf")
		}
		top = math.Max(top, math.Abs(v))
	}
	if top == 0 {
		return Angles{}, refuse("the zero matrix is not a rotation")
	}
	var q Matrix // det's sign from the matrix at max-norm 1 (no overflow)
	for k, v := range r {
		q[k] = v / top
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
$steps
	return Angles{$out}, nil
}

'''

#: JavaScript and TypeScript: the same text but for the types ($copysign, $compose, $decompose)
_ECMASCRIPT_REGION = '''\
// $title
const atan2 = Math.atan2, sqrt = Math.sqrt, fmax = Math.max, fabs = Math.abs;
const copysign = $copysign => (s < 0 || Object.is(s, -0) ? -Math.abs(m) : Math.abs(m));

$compose {
  if (!angles.every(Number.isFinite)) refuse("angles must be finite");
$radians
$trig
  return [
$rows
  ];
}

$decompose {
  if (!r.every(Number.isFinite)) refuse("the matrix holds NaN or inf");
  const top = Math.max(...r.map(Math.abs));
  if (top === 0) refuse("the zero matrix is not a rotation");
  const q = r.map((v) => v / top); // det's sign from the matrix at max-norm 1 (no overflow)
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
$steps
  return [$out];
}
'''
_JAVASCRIPT = _Language(
    name="JavaScript", region=_ECMASCRIPT_REGION, indent="  ", step="  ", radians="const a = angles;",
    from_degrees="const a = angles.map((v) => v * (Math.PI / 180));", to_degrees="{x} * (180 / Math.PI)",
    trig="const s{k} = {neg}Math.sin(a[{i}]), c{k} = Math.cos(a[{i}]);",
    statements=_Statements(declare="const {name} = {expr};", declare_reassigned="let {name} = {expr};",
                           assign="{name} = {expr};", locked="(by === 0 && bx === 0 ? 1 : 0)"),
    extra={"copysign": "(m, s)",
           "compose": "/** @param {number[]} angles @returns {number[]} */\nfunction compose(angles)",
           "decompose": "/** @param {number[]} r @returns {number[]} */\nfunction decompose(r)"})

_LANGUAGES: dict[str, _Language] = {
    "cpp": _Language(name="C++", region=_CPP_REGION, indent="  ", step="  ", radians="const Angles& a = angles;",
                     from_degrees="Angles a = angles;\n  for (double& v : a) v *= 3.141592653589793 / 180.0;",
                     to_degrees="{x} * (180.0 / 3.141592653589793)",
                     trig="double s{k} = {neg}std::sin(a[{i}]), c{k} = std::cos(a[{i}]);",
                     statements=replace(_C, functions={f: f"std::{f}" for f in _MATH})),
    "rust": _Language(name="Rust", region=_RUST_REGION, indent="    ", step="    ", radians="let a = angles;",
                      from_degrees="let a = angles.map(f64::to_radians);", to_degrees="{x}.to_degrees()",
                      trig="let (s{k}, c{k}) = ({neg}a[{i}].sin(), a[{i}].cos());",
                      statements=_Statements(declare="let {name} = {expr};",
                                             declare_reassigned="let mut {name} = {expr};", assign="{name} = {expr};",
                                             locked="(if by == 0.0 && bx == 0.0 { 1.0 } else { 0.0 })")),
    "java": _Language(name="Java", region=_JAVA_REGION, indent="        ", step="    ", radians="double[] a = angles;",
                      from_degrees="double[] a = {Math.toRadians(angles[0]), Math.toRadians(angles[1]), "
                                   "Math.toRadians(angles[2])};", to_degrees="Math.toDegrees({x})",
                      trig="double s{k} = {neg}Math.sin(a[{i}]), c{k} = Math.cos(a[{i}]);",
                      statements=replace(_C, functions={
                          "atan2": "Math.atan2", "sqrt": "Math.sqrt", "copysign": "Math.copySign",
                          "fmax": "Math.max", "fabs": "Math.abs"})),
    "go": _Language(name="Go", region=_GO_REGION, indent="\t", step="\t", radians="a := angles",
                    from_degrees="a := Angles{angles[0] * (math.Pi / 180), angles[1] * (math.Pi / 180), "
                                 "angles[2] * (math.Pi / 180)}", to_degrees="{x} * (180 / math.Pi)",
                    trig="s{k}, c{k} := {neg}math.Sin(a[{i}]), math.Cos(a[{i}])",
                    statements=_Statements(declare="{name} := {expr}", declare_reassigned="{name} := {expr}",
                                           assign="{name} = {expr}", locked="atLock(by, bx)", functions={
                                               "atan2": "math.Atan2", "sqrt": "math.Sqrt", "copysign": "math.Copysign",
                                               "fmax": "math.Max", "fabs": "math.Abs"})),
    "javascript": _JAVASCRIPT,
    "typescript": replace(_JAVASCRIPT, name="TypeScript", extra={
        "copysign": "(m: number, s: number): number", "compose": "function compose(angles: Angles): Matrix",
        "decompose": "function decompose(r: Matrix): Angles"}),
}

#: the languages whose fix is the template (:mod:`eulerlab.adapters.templates`) with its marked
#: region filled by :func:`template_body`
TEMPLATE_LANGUAGES: tuple[str, ...] = tuple(_LANGUAGES)


def template_body(lang: str, seq: str | Convention, *, degrees: bool = False) -> str:
    """The marked region of ``lang``'s template (``eulerlab adapters template LANG``): its
    ``compose`` and ``decompose``, one row each, with eulerlab's algorithm for ``seq``, in the
    template's types; bad input is refused the template's way (C++ and TypeScript ``refuse(message)``,
    Rust ``Err(message)``, Java ``throw refuse(message)``, Go ``refuse(message)`` as the error). The
    template speaks the line protocol (``eulerlab check exec:'COMMAND'``); :func:`templates.fill
    <eulerlab.adapters.templates.fill>` splices the region in.

    Args:
        lang: one of :data:`TEMPLATE_LANGUAGES`.
        seq: the three-axis convention.
        degrees: angles in and out in degrees (converted at the boundary, ``a * (pi / 180)``).

    Returns:
        The source text of the region (lines ending in newlines).

    Raises:
        ValueError: an unknown language (listing them) or not a three-axis sequence.

    Examples:
        >>> from eulerlab.adapters.fixes import template_body
        >>> "fn decompose(r: &Matrix) -> Result<Angles, String>" in template_body("rust", "ZYX")
        True
    """
    if lang not in _LANGUAGES:
        raise ValueError(f"no template body for {lang!r}; expected one of {', '.join(TEMPLATE_LANGUAGES)}")
    syntax, p = _LANGUAGES[lang], plan(seq)
    indent = syntax.indent
    trig = [syntax.trig.format(k=k + 1, i=i, neg="-" if k == 2 and p.negate_third else "")  # s3 = -sin: exact
            for k, i in enumerate(p.angles)]
    slots = {
        "title": f"{p.seq}: eulerlab's threshold-free algorithm, written by `eulerlab fix`"
                 + (", angles in degrees." if degrees else "."),
        "radians": indent + (syntax.from_degrees if degrees else syntax.radians),
        "trig": "\n".join(indent + line for line in trig),
        "rows": "\n".join(indent + syntax.step + ", ".join(p.compose[3 * r: 3 * r + 3]) + "," for r in range(3)),
        "steps": "\n".join(indent + line for line in _statements(_decompose_statements(p), syntax.statements)),
        "out": ", ".join(syntax.to_degrees.format(x=name) if degrees else name for name in p.out),
        **syntax.extra,
    }
    return string.Template(syntax.region).substitute(slots)


def language_name(lang: str) -> str:
    """How messages name ``lang`` (one of :data:`LANGUAGES`): ``"cpp"`` -> ``"C++"``."""
    return {"python": "Python", "c": "C"}.get(lang) or _LANGUAGES[lang].name


def c_symbol(name: str) -> str:
    """``name`` if it is a C identifier, else ValueError naming it."""
    if not (name.isidentifier() and name.isascii()):
        raise ValueError(f"{name!r} is not a C identifier; expected a symbol name such as 'decompose'")
    return name


def _decompose_statements(p: Plan) -> list[str]:
    """decompose's neutral statements from a row-major ``r`` on: its entries ``r00 .. r22``, the
    canonical ``m00 .. m22``, then :func:`_decompose_body`."""
    unpack = [f"r{i}{j} = r[{3 * i + j}]" for i in range(3) for j in range(3)]
    return unpack + [f"{k} = {v}" for k, v in p.entries.items()] + _decompose_body(p)


def _statements(lines: list[str], style: _Statements) -> list[str]:
    """Neutral statements (``name = expr``) in a C-like language: each name declared where it is
    first assigned (as ``style.declare_reassigned`` where it is assigned again later), the math
    functions renamed as ``style.functions`` says, the lock test written as ``style.locked``."""
    names = [line.partition(" = ")[0] for line in lines]
    again = {name for name in names if names.count(name) > 1}
    declared: set[str] = set()
    out = []
    for name, line in zip(names, lines):
        expr = _FUNCTION.sub(lambda m: style.functions.get(m[1], m[1]) + "(", line.partition(" = ")[2])
        expr = expr.replace("LOCKED(by, bx)", style.locked)
        form = style.assign if name in declared else style.declare_reassigned if name in again else style.declare
        out.append(form.format(name=name, expr=expr))
        declared.add(name)
    return out
