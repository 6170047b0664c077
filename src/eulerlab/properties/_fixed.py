"""Properties on fixed, hand-made inputs: robustness to input kinds, non-finite values,
non-rotations and mutation, and continuity along geodesics through and near the lock (of decompose,
and of from_quaternion on the same paths as quaternions).

Each failure of a :class:`Finding` carries its severity (see :mod:`.catalogue`): input handling
(refusals, non-finite or non-rotation input accepted, mutated inputs) is *fragile*; an input kind
whose answer differs from the plain array's is *wrong* above 1e-6, *imprecise* below; a jump
along a lock path that is not a class move (both answers being rotations of their inputs) is
*non-canonical*.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import _rotations, ambiguity, so3
from ..conventions import Convention
from ..targets import Target
from ..targets import describe as _describe
from ._catalogue import ROUND_TRIP_TOL
from ._results import Severity

__all__ = ["CONTINUITY", "FIXED_PROPERTIES", "QUATERNION_FIXED", "Failure", "Finding", "FixedProperty", "continuity",
           "input_kinds", "no_mutation", "non_finite", "non_rotation", "offered_fixed", "quaternion_continuity",
           "quaternion_no_mutation", "quaternion_no_rotation", "quaternion_no_rotation_failure"]


@dataclass(frozen=True)
class Failure:
    """One failure of a fixed-input property.

    Attributes:
        input: what the implementation was given (angles in radians, or matrices).
        output: what it answered (None where it raised).
        message: one sentence for reports.
        severity: what kind of wrong it is.
        error: how far off the answer is (inf where there is no measure: a refusal, a mutation).
        direction: the function called, one of :data:`~eulerlab.targets.DIRECTIONS` (for the reproduction).
        given: the object passed to the function, exactly (a list, a float32 or read-only array, a
            batch of one), for a reproduction that rebuilds it; None: ``input`` as a float64 array.
    """

    input: Any
    output: Any
    message: str
    severity: Severity
    error: float = math.inf
    direction: str = "decompose"
    given: Any = None


@dataclass
class Finding:
    """What a fixed-input property found."""

    name: str
    family: str
    description: str
    failures: list[Failure] = field(default_factory=list)
    max_error: float | None = None
    notes: list[str] = field(default_factory=list)
    skip: str | None = None
    samples: int = 0

    def add(self, failure: Failure | None) -> None:
        """Count one input, and record its failure (None: it passed)."""
        self.samples += 1
        if failure is not None:
            self.failures.append(failure)


@dataclass(frozen=True)
class FixedProperty:
    """A fixed-input property as data, for the engine and the pytest plugin.

    Attributes:
        name: its id in reports (the name of the :class:`Finding` that ``run`` returns).
        family: its family.
        description: one line.
        run: ``(target, rng) -> Finding``.
        group: whose functions it calls, ``"matrices"`` or ``"quaternions"`` (as
            :attr:`~._catalogue.Property.group`).
    """

    name: str
    family: str
    description: str
    run: Callable[[Target, np.random.Generator], Finding]
    group: str = "matrices"


def _one_or_batch(target: Target, x: np.ndarray) -> Any:
    """A single input for scalar targets, a batch of one for batched ones."""
    return x[None] if target.batched else x


def _squeeze(out: Any, target: Target) -> np.ndarray:
    arr = np.asarray(out, dtype=float)
    return arr[0] if target.batched and arr.ndim > 1 else arr


def _variants(base: np.ndarray) -> list[Any]:
    """The same numbers as a list, float32, Fortran-ordered, read-only and strided array (each named
    by :func:`input_kind`; a 1-d Fortran-ordered array is a plain one)."""
    ro = base.copy()
    ro.flags.writeable = False
    big = np.zeros(tuple(2 * n for n in base.shape))
    view = big[tuple(slice(None, None, 2) for _ in base.shape)]
    view[...] = base
    return [base.tolist(), base.astype(np.float32), np.asfortranarray(base), ro, view]


def input_kinds(target: Target) -> Finding:
    """Lists, float32, Fortran-ordered, read-only and strided arrays give the same answers as the
    plain float64 array (whether that answer is right is round-trip's business)."""
    f = Finding("input-kinds", "robustness", "lists, float32, Fortran-order, read-only and strided arrays work")
    checks: list[tuple[str, np.ndarray]] = []
    if target.decompose_fn is not None:
        m = _family_matrix(target)
        checks.append(("decompose", m if target.batched else m[0]))
    if target.compose_fn is not None:
        a = np.array([[0.3, -0.5, 1.1][: target.conv.n_axes]] * 2)
        a = np.degrees(a) if target.degrees else a
        checks.append(("compose", a if target.batched else a[0]))
    for which, base in checks:
        plain = _plain_answer(target, which, base)
        for value in _variants(base):
            f.add(kind_failure(target, which, value, plain, f.notes))
    return f


def input_kind(value: Any) -> str:
    """What kind of input ``value`` is, as :func:`input_kinds` names them: ``"list"``,
    ``"float32"``, ``"read-only"``, ``"Fortran-order"``, ``"strided view"`` or ``"float64"``."""
    if not isinstance(value, np.ndarray):
        return "list"
    if value.dtype == np.float32:
        return "float32"
    if not value.flags.writeable:
        return "read-only"
    if value.flags.f_contiguous and not value.flags.c_contiguous:
        return "Fortran-order"
    return "float64" if value.flags.c_contiguous else "strided view"


def kind_failure(target: Target, which: str, value: Any, plain: np.ndarray | None = None,
                 notes: list[str] | None = None) -> Failure | None:
    """``which`` on ``value`` (passed as is) against its answer on the same numbers as a plain
    float64 array (``plain``; computed here where None): a refusal is fragile, a different answer
    wrong above 1e-6 and imprecise below (tolerance 1e-5 for float32, 1e-9 otherwise); None where
    it agrees. A float64 answer to float32 input is a note (in ``notes``), not a failure."""
    label = input_kind(value)
    base = np.array(value, dtype=float)
    plain = _plain_answer(target, which, base) if plain is None else plain
    try:
        got = np.asarray(target.call_raw(which, value))
    except Exception as exc:  # noqa: BLE001
        return Failure(base, None, f"{which} raised on a {label} input: {_describe(exc)}", "fragile",
                       direction=which, given=value)
    if label == "float32" and got.dtype == np.float64 and notes is not None:
        notes.append(f"{which} returns float64 for float32 input")
    err = _kind_error(target, which, base, got, plain)
    if err <= (1e-5 if label == "float32" else 1e-9):
        return None
    against = "the plain array's answer" if plain is not None else "the right answer"
    return Failure(base, got.tolist(), f"{which} on a {label} input is off by {err:.3g} from {against}",
                   "imprecise" if err <= ROUND_TRIP_TOL else "wrong", err, which, value)


def _plain_answer(target: Target, which: str, base: np.ndarray) -> np.ndarray | None:
    """The answer on the plain float64 C-ordered array, or None where it raised or is not finite."""
    try:
        out = np.asarray(target.call_raw(which, base.copy()), dtype=float)
    except Exception:  # noqa: BLE001 - a refusal of valid input is round-trip's finding
        return None
    return out if np.isfinite(out).all() else None


def _family_matrix(target: Target) -> np.ndarray:
    conv = target.conv
    if conv.n_axes == 3:
        return so3.random_rotations(3, seed=123)
    return _rotations.compose(np.array([[0.3, -0.5, 1.1][: conv.n_axes]] * 3), conv)


def _kind_error(target: Target, which: str, base: np.ndarray, got: np.ndarray, plain: np.ndarray | None) -> float:
    """How far the answer for ``base`` is from the ``plain`` array's answer (from the right one
    where there is none); inf if not finite or the wrong shape."""
    conv = target.conv
    with np.errstate(all="ignore"):
        if which == "decompose":
            out = np.asarray(got, dtype=float)
            if out.size != base.size // 9 * conv.n_axes or not np.isfinite(out).all():
                return math.inf
            out = out.reshape(-1, conv.n_axes)
            out = np.radians(out) if target.degrees else out
            if plain is None:
                ref = base.reshape(-1, 3, 3)
            else:
                ref_angles = plain.reshape(-1, conv.n_axes)
                ref = _rotations.compose(np.radians(ref_angles) if target.degrees else ref_angles, conv)
            if ref.shape[0] != out.shape[0]:
                return math.inf
            return float(np.max(np.abs(_rotations.compose(out, conv) - ref)))
        a = np.radians(base) if target.degrees else base
        m = np.asarray(got, dtype=float)
        ref = _rotations.compose(a, conv) if plain is None else plain
        if m.shape != ref.shape or not np.isfinite(m).all():
            return math.inf
        return float(np.max(np.abs(m - ref)))


def non_finite(target: Target) -> Finding:
    """NaN or inf in: NaN out, or a ValueError; never finite angles."""
    f = Finding("non-finite", "robustness", "NaN/inf input gives NaN or a ValueError, never a finite answer")
    cases: list[tuple[str, np.ndarray]] = []
    if target.decompose_fn is not None:
        r = _family_matrix(target)[0]
        for i, j, v in ((1, 2, np.nan), (0, 0, np.inf), (2, 1, -np.inf)):
            m = r.copy()
            m[i, j] = v
            cases.append(("decompose", m))
    if target.compose_fn is not None:
        cases += [("compose", a) for a in _non_finite_angles(target)]
    for which, x in cases:
        f.add(non_finite_failure(target, which, _one_or_batch(target, x.copy())))
    return f


def _non_finite_angles(target: Target) -> list[np.ndarray]:
    """Angles of the target's sequence with a NaN, and with an inf, first."""
    out = []
    for v in (np.nan, np.inf):
        a = np.array([0.3, -0.5, 1.1][: target.conv.n_axes])
        a[0] = v
        out.append(a)
    return out


def non_finite_failure(target: Target, which: str, given: Any, what: str = "non-finite input") -> Failure | None:
    """``which`` on ``given`` (input with no answer, passed as is: ``what`` it is): a ValueError or
    NaN passes; finite values or another exception are fragile."""
    shown = np.asarray(given, dtype=float)
    shown = shown[0] if target.batched and shown.ndim > (2 if which == "decompose" else 1) else shown
    try:
        out = np.asarray(target.call_raw(which, given), dtype=float)
    except ValueError:
        return None
    except Exception as exc:  # noqa: BLE001
        return Failure(shown, None, f"{which} raised {_describe(exc)} on {what}; expected NaN or a ValueError",
                       "fragile", direction=which, given=given)
    if np.isfinite(out).all():
        return Failure(shown, out.tolist(), f"{which} returned finite values for {what}", "fragile",
                       direction=which, given=given)
    return None


def non_rotation(target: Target) -> Finding:
    """Reflections: a ValueError or NaN. Far-from-orthogonal matrices: a ValueError, NaN, or the
    angles of the nearest rotation. Anything else is a silent wrong answer (not counted where the
    implementation gets the nearest rotation itself wrong: that is round-trip's finding)."""
    f = Finding("non-rotation", "robustness", "reflections and far-from-orthogonal matrices are rejected")
    if target.decompose_fn is None:
        f.skip = "no decompose"
        return f
    r = _family_matrix(target)[0]
    shear = np.array([[1.0, 0.3, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    for m in (-r, r @ np.diag([1.0, 1.0, -1.0]), 2 * r, r @ shear):  # two reflections, a scaled and a sheared R
        f.add(non_rotation_failure(target, m))
    return f


def _what_matrix(m: np.ndarray) -> str:
    """A non-rotation in a few words, from the matrix alone: ``"a reflection (det -1)"``, ``"a
    matrix 3 from orthogonal (det 8)"``."""
    det = float(np.linalg.det(m))
    if det < 0:
        return f"a reflection (det {det:.3g})"
    return f"a matrix {float(np.max(np.abs(m @ m.T - np.eye(3)))):.3g} from orthogonal (det {det:.3g})"


def non_rotation_failure(target: Target, m: np.ndarray) -> Failure | None:
    """decompose of the non-rotation ``m`` (3, 3): a ValueError or NaN passes; for a reflection
    (det < 0) finite angles are fragile, otherwise angles neither an error nor the nearest
    rotation's are (only where the implementation decomposes that nearest rotation right)."""
    label = _what_matrix(m)
    given = _one_or_batch(target, m.copy())
    try:
        out = _squeeze(target.call_raw("decompose", given), target)
    except ValueError:
        return None
    except Exception as exc:  # noqa: BLE001
        return Failure(m, None, f"{label}: raised {_describe(exc)}; expected a ValueError or NaN", "fragile",
                       given=given)
    if not np.isfinite(out).all():
        return None
    if np.linalg.det(m) < 0:
        return Failure(m, out.tolist(), f"{label}: returned finite angles for a reflection", "fragile", given=given)
    out = np.radians(out) if target.degrees else out
    nearest = so3.project(m)
    if not _right_on(target, nearest):
        return None
    err = float(np.max(np.abs(_rotations.compose(out, target.conv) - nearest)))
    if err <= 1e-6:
        return None
    return Failure(m, out.tolist(), f"{label}: angles are neither an error nor those of the nearest rotation "
                                    f"(off by {err:.3g})", "fragile", err, given=given)


def _right_on(target: Target, rotation: np.ndarray) -> bool:
    """True when the implementation decomposes the (3, 3) ``rotation`` right (to 1e-6)."""
    out = target.decompose(rotation[None]).values
    if not np.isfinite(out).all():
        return False
    return bool(np.max(np.abs(_rotations.compose(out, target.conv)[0] - rotation)) <= ROUND_TRIP_TOL)


def no_mutation(target: Target) -> Finding:
    """compose and decompose leave their input arrays untouched."""
    f = Finding("no-mutation", "robustness", "input arrays are not modified")
    tests = []
    if target.decompose_fn is not None:
        tests.append(("decompose", _family_matrix(target) * (1 + 1e-9)))
    if target.compose_fn is not None:
        tests.append(("compose", np.array([[0.3, -0.5, 1.1][: target.conv.n_axes]] * 3) * 7.0))
    for which, batch in tests:
        f.add(mutation_failure(target, which, np.array(batch if target.batched else batch[0])))
    return f


def mutation_failure(target: Target, which: str, x: np.ndarray) -> Failure | None:
    """``which`` on the array ``x``: fragile where ``x`` holds other values afterwards (whatever the
    call returned or raised: exceptions are other properties' business)."""
    keep = x.copy()
    try:
        target.call_raw(which, x)
    except Exception:  # noqa: BLE001
        pass
    if np.array_equal(x, keep, equal_nan=True):
        return None
    return Failure(keep, x.tolist(), f"{which} modified its input array", "fragile", direction=which, given=keep)


def continuity(target: Target, rng: np.random.Generator, n_paths: int = 12, half: int = 100) -> Finding:
    """Along geodesics through and near the lock, angles move only by class moves, up to what the
    rotation resolves: the middle angle and the identifiable combination change by at most
    8 steps, and the free combination by at most 8 steps / sin(distance to the lock). Only
    neighbours whose answers are both rotations of their inputs count (a wrong or NaN answer is
    round-trip's finding)."""
    f = Finding("continuity", "continuity", "geodesics through/near the lock: angles jump only by class moves")
    return _along_lock_paths(f, target, "decompose", rng, n_paths, half)


def quaternion_continuity(target: Target, rng: np.random.Generator, n_paths: int = 12, half: int = 100) -> Finding:
    """:func:`continuity` for from_quaternion: the same geodesics through and near the lock, as the
    quaternions a filter's output moves along (signs kept continuous, so neighbours are close as
    4-vectors too), with the same rule for the angles' jumps."""
    f = Finding("quaternion-continuity", "continuity",
                "quaternion paths through/near the lock: angles jump only by class moves")
    return _along_lock_paths(f, target, "from_quaternion", rng, n_paths, half)


def _along_lock_paths(f: Finding, target: Target, which: str, rng: np.random.Generator, n_paths: int,
                      half: int) -> Finding:
    """``f`` with the jumps of ``which`` (decompose, or from_quaternion of the rotations as
    sign-continuous (x, y, z, w) quaternions) along :func:`_lock_paths`: one failure per path
    whose worst jump is not a class move."""
    if target.function(which) is None:
        f.skip = f"no {which}"
        return f
    if not target.conv.has_lock:
        f.skip = f"{target.conv.seq!r} has no lock"
        return f
    step, worst = 1e-3 / half, 0.0
    for path in _lock_paths(target.conv, rng, n_paths, half):
        x, rot = path, path
        if which == "from_quaternion":
            x = _sign_continuous(_rotations.matrix_to_quaternion(path))
            rot = _rotations.quaternion_to_matrix(x)
        res = target.call(which, x)
        f.samples += path.shape[0]
        score, d = _jumps(target.conv, rot, res.values, step)
        k = int(np.argmax(score))
        worst = max(worst, float(score[k]))
        if score[k] > 1e-6:
            f.failures.append(Failure(x[k : k + 2], res.values[k : k + 2].tolist(),
                                      _jump_message(float(score[k]), step, float(d[k])), "non-canonical",
                                      float(score[k]), direction=which))
    f.max_error = worst
    return f


def _lock_paths(conv: Convention, rng: np.random.Generator, n_paths: int, half: int) -> Iterator[np.ndarray]:
    """``n_paths`` geodesics (2 half + 1, 3, 3) of 2e-3 rad, through the lock (two in three of them:
    at a random split, alternately at each lock value) or 1e-12 to 1e-5 beside it, the middle
    sample exactly at their centre."""
    t = np.linspace(-1e-3, 1e-3, 2 * half + 1)
    t[half] = 0.0
    for p in range(n_paths):
        lock = conv.lock_values[p % 2]
        center = _rotations.compose([rng.uniform(-180, 180), math.degrees(lock), rng.uniform(-180, 180)], conv,
                                   degrees=True)
        if p % 3 == 2:  # near, not through, the lock
            center = center @ so3.exp(rng.standard_normal(3) * 10 ** rng.uniform(-12, -5))
        axis = rng.standard_normal(3)
        axis /= np.linalg.norm(axis)
        yield center @ so3.exp(t[:, None] * axis)


def _sign_continuous(q: np.ndarray) -> np.ndarray:
    """(n, 4) quaternions with each one's sign flipped where it points away from the one before
    (q and -q are one rotation): a path of rotations as a path of nearby 4-vectors."""
    flips = np.concatenate([[0], np.cumsum(np.einsum("ij,ij->i", q[1:], q[:-1]) < 0)])
    out: np.ndarray = np.where((flips % 2 == 1)[:, None], -q, q)
    return out


def _jumps(conv: Convention, path: np.ndarray, values: np.ndarray, step: float) -> tuple[np.ndarray, np.ndarray]:
    """For neighbours along ``path`` (n, 3, 3), ``step`` rad apart, with the answers ``values`` (n, k):
    (n - 1) how far each move of the angles exceeds what a class move allows (the middle angle and
    the identifiable combination 8 steps, the free one 8 steps / sin(distance to the lock); -inf
    where an answer is not its input's rotation: round-trip's finding), and the distances to the
    lock."""
    finite = np.isfinite(values).all(axis=1)
    a = np.where(finite[:, None], values, 0.0)
    with np.errstate(all="ignore"):
        right = finite & (np.max(np.abs(_rotations.compose(a, conv) - path), axis=(1, 2)) <= ROUND_TRIP_TOL)
    pair = right[:-1] & right[1:]
    prev, nxt = a[:-1], ambiguity.nearest(a[1:], conv, a[:-1])
    kappa = ambiguity.identifiable_sign(prev[:, 1], conv)
    d = np.minimum(ambiguity.lock_distance(prev, conv), ambiguity.lock_distance(nxt, conv))
    delta = nxt - prev
    fixed = np.abs(delta[:, 0] + kappa * delta[:, 2])
    free = np.abs(delta[:, 0] - kappa * delta[:, 2]) * np.sin(d)
    score = np.where(pair, np.maximum(np.maximum(np.abs(delta[:, 1]), fixed), free) - 8 * step, -np.inf)
    return score, d


def _jump_message(score: float, step: float, d: float) -> str:
    return (f"a jump of {score + 8 * step:.3g} rad between neighbouring samples {step:.0e} apart, {d:.2g} from "
            "the lock, that is not a class move")


def jump_failure(target: Target, pair: np.ndarray) -> Failure | None:
    """decompose of two neighbouring rotations ``pair`` (2, 3, 3), or from_quaternion of two
    neighbouring quaternions (2, 4), as (x, y, z, w): non-canonical where the angles jump by more
    than a class move allows (:func:`continuity`'s rule, the step being their angle apart); None
    otherwise."""
    quaternions = pair.shape[-1] == 4
    rot = _rotations.quaternion_to_matrix(pair) if quaternions else pair
    step = float(so3.geodesic_distance(rot[0], rot[1]))
    values = (target.from_quaternion(pair) if quaternions else target.decompose(pair)).values
    score, d = _jumps(target.conv, rot, values, step)
    if not score[0] > 1e-6:
        return None
    return Failure(pair, values.tolist(), _jump_message(float(score[0]), step, float(d[0])), "non-canonical",
                   float(score[0]), direction="from_quaternion" if quaternions else "decompose")


#: quaternions in (x, y, z, w) with no rotation (reordered for the target's layout)
_NO_ROTATION = ([np.nan, 0.0, 0.0, 1.0], [0.0, np.inf, 0.0, 1.0], [0.0, 0.0, 0.0, 0.0])


def quaternion_no_rotation(target: Target) -> Finding:
    """NaN, inf and zero quaternions to from_quaternion, NaN and inf angles to to_quaternion: NaN
    out or a ValueError, never a finite answer (``atan2(0, 0)`` gives zero angles for the zero
    quaternion, silently). Any other nonzero quaternion stands for the rotation of q / |q|."""
    f = Finding("quaternion-input", "robustness", "NaN, inf and zero quaternions give NaN or a ValueError")
    cases: list[tuple[str, np.ndarray]] = []
    if target.from_quaternion_fn is not None:  # in the target's layout
        cases += [("from_quaternion", target.as_given("from_quaternion", np.array(q))) for q in _NO_ROTATION]
    if target.to_quaternion_fn is not None:
        cases += [("to_quaternion", a) for a in _non_finite_angles(target)]
    for which, x in cases:
        f.add(quaternion_no_rotation_failure(target, which, _one_or_batch(target, x.copy())))
    return f


def quaternion_no_rotation_failure(target: Target, which: str, given: Any) -> Failure | None:
    """``which`` on ``given`` (a quaternion with no rotation for from_quaternion, non-finite angles
    for to_quaternion; passed as is): as :func:`non_finite_failure`, in words for what it was given."""
    x = np.asarray(given, dtype=float)
    if which != "from_quaternion":
        what = "non-finite angles"
    elif not np.isfinite(x).all():
        what = "a NaN quaternion" if np.isnan(x).any() else "an infinite quaternion"
    else:
        what = "the zero quaternion" if not x.any() else f"a quaternion of norm {float(np.linalg.norm(x)):.3g}"
    return non_finite_failure(target, which, given, what)


def quaternion_no_mutation(target: Target) -> Finding:
    """from_quaternion and to_quaternion leave their input arrays untouched (one that normalises in
    place changes the caller's quaternion)."""
    f = Finding("quaternion-no-mutation", "robustness", "input arrays are not modified")
    tests = []
    if target.from_quaternion_fn is not None:  # not unit: normalising in place would show
        tests.append(("from_quaternion", np.array([[0.2, -0.4, 0.6, 1.5]] * 3)))
    if target.to_quaternion_fn is not None:
        tests.append(("to_quaternion", np.array([[0.3, -0.5, 1.1][: target.conv.n_axes]] * 3) * 7.0))
    for which, batch in tests:
        f.add(mutation_failure(target, which, np.array(batch if target.batched else batch[0])))
    return f


def _no_rng(fn: Callable[[Target], Finding]) -> Callable[[Target, np.random.Generator], Finding]:
    return lambda target, rng: fn(target)


#: The robustness properties on fixed inputs (the engine runs :data:`CONTINUITY` after them).
FIXED_PROPERTIES: tuple[FixedProperty, ...] = (
    FixedProperty("input-kinds", "robustness", "lists, float32, Fortran-order, read-only and strided arrays work",
                  _no_rng(input_kinds)),
    FixedProperty("non-finite", "robustness", "NaN/inf input gives NaN or a ValueError, never a finite answer",
                  _no_rng(non_finite)),
    FixedProperty("non-rotation", "robustness", "reflections and far-from-orthogonal matrices are rejected",
                  _no_rng(non_rotation)),
    FixedProperty("no-mutation", "robustness", "input arrays are not modified", _no_rng(no_mutation)),
)
#: Continuity along lock paths (it draws the paths from the check's random generator).
CONTINUITY = FixedProperty("continuity", "continuity",
                           "geodesics through/near the lock: angles jump only by class moves", continuity)
#: The quaternion functions' robustness on fixed inputs, and from_quaternion's continuity along lock paths.
QUATERNION_FIXED: tuple[FixedProperty, ...] = (
    FixedProperty("quaternion-input", "robustness", "NaN, inf and zero quaternions give NaN or a ValueError",
                  _no_rng(quaternion_no_rotation), "quaternions"),
    FixedProperty("quaternion-no-mutation", "robustness", "input arrays are not modified",
                  _no_rng(quaternion_no_mutation), "quaternions"),
    FixedProperty("quaternion-continuity", "continuity",
                  "quaternion paths through/near the lock: angles jump only by class moves", quaternion_continuity,
                  "quaternions"),
)


def offered_fixed(target: Target) -> tuple[FixedProperty, ...]:
    """The fixed-input properties of the groups ``target`` offers a function of, in the order they
    run (as :func:`~._catalogue.offered_properties`)."""
    return ((*FIXED_PROPERTIES, CONTINUITY) if target.offers_matrices else ()) + \
        (QUATERNION_FIXED if target.offers_quaternions else ())
