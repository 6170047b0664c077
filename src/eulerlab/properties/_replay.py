"""Reproductions: a finding's input replayed against one property, and the line that does it.

A report gives every finding a one-line Python reproduction (:func:`repro_snippet`): it loads the
target, rebuilds the exact input that failed (its bits, and its kind: a list, a float32, read-only,
Fortran-ordered or strided array, a NaN), prints what the function answers, and ends in
:func:`replay`, which checks that one input against the property as the check did and raises
``AssertionError`` with the finding's message when it fails. So the line fails, with the report's
words, for as long as the bug is there, and passes once it is fixed.

:func:`replay` measures what the catalogue measures, on the one input: the sampled properties through
their own ``measure`` (a :class:`~._catalogue.Probe` on a case of one row, or of the few rows a
property of the whole sample needs), the fixed-input ones through the per-input check their sweep
uses (:func:`~._fixed.kind_failure` and its siblings).
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..targets import Target
from ._catalogue import PROPERTIES, Probe, Property
from ._fixed import (
    CONTINUITY,
    FIXED_PROPERTIES,
    QUATERNION_FIXED,
    Failure,
    FixedProperty,
    input_kind,
    jump_failure,
    kind_failure,
    mutation_failure,
    non_finite_failure,
    non_rotation_failure,
    quaternion_no_rotation_failure,
)
from ._quaternion_readings import QuaternionRelabelled
from ._root_causes import Relabelled

__all__ = ["catalogue_entry", "replay", "repro_snippet"]

#: the fixed-input properties that run in both directions: their replay is told which
_BOTH_WAYS = ("input-kinds", "non-finite", "no-mutation", "quaternion-input", "quaternion-no-mutation")


def catalogue_entry(name: str) -> Property | FixedProperty:
    """The sampled or fixed-input property called ``name`` (e.g. ``"round-trip"``, ``"continuity"``).

    Raises:
        ValueError: naming ``name`` and listing the known properties.
    """
    every: tuple[Property | FixedProperty, ...] = (*PROPERTIES, *FIXED_PROPERTIES, CONTINUITY, *QUATERNION_FIXED)
    entries = {p.name: p for p in every}
    if name not in entries:
        raise ValueError(f"unknown property {name!r}; expected one of {', '.join(entries)}")
    return entries[name]


def replay(target: Target, finding: str, x: Any, direction: str | None = None) -> None:
    """Check the one input ``x`` against the property of ``finding``, as :func:`~.check` did.

    Args:
        target: the implementation (as :func:`~eulerlab.properties.load_target` or
            :func:`~eulerlab.properties.relabel` gives it).
        finding: the finding's name in the report: ``"round-trip[near-lock]"`` (a sampled
            property and its case), ``"input-kinds"``, ``"non-finite"``, ``"non-rotation"``,
            ``"no-mutation"``, ``"continuity"`` or ``"quaternion-continuity"``.
        x: the input exactly as the function takes it: for a sampled property one input (a (3, 3)
            matrix, angles in the target's own unit, or a quaternion in its own layout) or several
            (for ``lock-split``, a property of the whole sample); for a fixed-input one the object
            passed, kind and batch included; for ``continuity`` two neighbouring matrices (2, 3, 3),
            for ``quaternion-continuity`` two neighbouring quaternions (2, 4) in the target's layout.
        direction: ``"compose"`` or ``"decompose"``, for ``input-kinds``, ``non-finite`` and
            ``no-mutation``; ``"from_quaternion"`` or ``"to_quaternion"`` for ``quaternion-input``
            and ``quaternion-no-mutation`` (the others know theirs).

    Returns:
        None, where the input passes (a reproduction that runs through: the bug is fixed).

    Raises:
        AssertionError: the input fails the property; the message is the finding's (what is wrong,
            by how much, and the bound).
        ValueError: an unknown finding, a direction missing or not one of the two.

    Examples:
        >>> import numpy as np
        >>> from eulerlab.properties import load_target, replay
        >>> with load_target("eulerlab", seq="ZYX", isolate=False) as t:
        ...     replay(t, "round-trip[haar]", np.eye(3))            # passes: nothing raised
    """
    name, _, case = finding.partition("[")
    case = case.removesuffix("]")
    entry = catalogue_entry(name)
    if isinstance(entry, Property):
        if case not in entry.cases:
            raise ValueError(f"{finding!r}: {name} runs on the cases {', '.join(entry.cases)}; expected "
                             f"'{name}[CASE]' with one of them")
        _replay_sampled(target, entry, case, np.asarray(x, dtype=float))
        return
    ways = ("to_quaternion", "from_quaternion") if entry.group == "quaternions" else ("compose", "decompose")
    if name in _BOTH_WAYS and direction not in ways:
        raise ValueError(f"{finding!r} needs the direction: {ways[0]!r} or {ways[1]!r}, got {direction!r}")
    failure = _fixed_failure(target, name, x, direction or ways[1])
    if failure is not None:
        raise AssertionError(f"{finding} [{target.seq}] ({failure.severity}): {failure.message}")


def _fixed_failure(target: Target, name: str, x: Any, direction: str) -> Failure | None:
    if name == "input-kinds":
        return kind_failure(target, direction, x)
    if name == "non-finite":
        return non_finite_failure(target, direction, x)
    if name == "quaternion-input":
        return quaternion_no_rotation_failure(target, direction, x)
    if name in ("no-mutation", "quaternion-no-mutation"):
        return mutation_failure(target, direction, np.asarray(x))
    m = np.asarray(x, dtype=float)
    if name == "continuity":
        return jump_failure(target, m.reshape(2, 3, 3))
    if name == "quaternion-continuity":  # two neighbouring quaternions in the target's layout
        return jump_failure(target, target.from_given("from_quaternion", m.reshape(2, 4)))
    return non_rotation_failure(target, m.reshape(-1, 3, 3)[0])


def _replay_sampled(target: Target, prop: Property, case: str, x: np.ndarray) -> None:
    """``prop`` on the rows of ``x`` (one input, or several), as the sweep measures it."""
    direction = prop.direction
    rows = target.from_given(direction, x[None] if x.ndim == (2 if direction == "decompose" else 1) else x)
    probe = Probe(target, {case: rows})
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        errors = prop.measure(probe, case)
        bad = prop.failing(errors) & ~probe.not_run(case)
        if not bad.any():
            return
        severities = prop.severities(probe, case, errors)
    k = int(np.flatnonzero(bad)[np.argmax(np.where(np.isnan(errors[bad]), np.inf, errors[bad]))])
    call = probe.call(direction, case)
    raised = f"; it raised {call.errors[k]}" if call.errors[k] else ""
    extra = prop.explain(probe, case, rows[k], call.values[k]) if prop.explain else ""
    raise AssertionError(f"{prop.name}[{case}] [{target.seq}] ({severities[k]}): {prop.description}: error "
                         f"{errors[k]:.3g} over the bound {prop.threshold:.3g}{raised}{extra}")


def repro_snippet(target: Target, direction: str, x: ArrayLike, finding: str, given: Any = None, *,
                  show: bool = True) -> str:
    """The one-line Python reproduction of a finding: loads the target (a relabelled one through
    :func:`~.root_causes.relabel`), rebuilds the input (``x``, radians for compose; or ``given``,
    the object a fixed-input property passed, its kind kept), prints the function's answer
    (``show``: where the call answered, and never before a mutation check, which the call would
    spoil) and ends in :func:`replay` on ``finding`` (``"round-trip[near-lock]"``, ``"input-kinds"``),
    whose message says what is wrong."""
    fn = f"t.{direction}_fn"
    if given is not None:
        build, call = _literal(given), f"{fn}(x)"
    else:
        arr = target.as_given(direction, x)
        build = f"x = np.array({_hex_literal(arr)})"
        if arr.ndim == (2 if direction == "decompose" else 1):
            call = f"{fn}(x[None])" if target.batched else f"{fn}(x)"
        else:  # several inputs (neighbouring samples of a path, a sample's rows)
            call = f"{fn}(x)" if target.batched else f"[{fn}(v) for v in x]"
    if isinstance(target, Relabelled | QuaternionRelabelled):
        imports, load = target.loader()
    else:
        imports, load = "from eulerlab.properties import load_target", target.load_expression()
    name = finding.partition("[")[0]
    needs = f", {direction!r}" if name in _BOTH_WAYS else ""
    shown = f"print({call}); " if show and name != "no-mutation" else ""
    return (f"import numpy as np; {imports}; from eulerlab.properties import replay; t = {load}; "
            f"h = float.fromhex; {build}; {shown}replay(t, {finding!r}, x{needs})")


def _literal(given: Any) -> str:
    """Statements that rebuild ``given`` as ``x``: its bits, and its kind (:func:`~._fixed.input_kind`)."""
    kind = input_kind(given)
    values = _hex_literal(np.asarray(given, dtype=float))
    if kind == "list":
        return f"x = {values}"
    if kind == "float32":
        return f"x = np.array({values}, dtype=np.float32)"
    if kind == "Fortran-order":
        return f"x = np.asfortranarray({values})"
    if kind == "read-only":
        return f"x = np.array({values}); x.flags.writeable = False"
    if kind == "strided view":
        shape = tuple(2 * n for n in np.shape(given))
        every = ", ".join("::2" for _ in shape)
        return f"x = np.zeros({shape})[{every}]; x[...] = {values}"
    return f"x = np.array({values})"


def _hex_literal(arr: np.ndarray) -> str:
    if arr.ndim == 0:
        return f"h('{float(arr).hex()}')"
    return "[" + ", ".join(_hex_literal(v) for v in arr) + "]"
