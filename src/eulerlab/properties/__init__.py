"""The property suites: point them at any Euler implementation and learn where it breaks.

* :func:`load_target` loads an implementation under test (file, ``module:attr``, adapter name);
* :func:`check` runs the whole catalogue (:data:`PROPERTIES` and the fixed-input properties) and
  returns a :class:`CheckReport`; when the implementation follows another convention than it
  declares, the report's root causes name the :class:`TargetReading` (a :class:`Reading` per
  direction) and :func:`relabel` reads the target that way (for quaternion functions the
  :class:`QuaternionReading`, the component order and handedness, and :func:`relabel_quaternions`);
  every finding's reproduction ends in :func:`replay`, which checks its input against the property
  again;
* :mod:`eulerlab.properties.strategies` has the singularity-aware Hypothesis strategies.
"""

from .._readings import Reading
from ..targets import (
    Composer,
    Decomposer,
    Implementation,
    QuaternionComposer,
    QuaternionDecomposer,
    Target,
    TargetError,
    load_target,
)
from . import strategies
from ._catalogue import FAMILIES, PROPERTIES, QUATERNION_PROPERTIES, Property
from ._examples import ExampleStore, examples_folder
from ._fixed import FIXED_PROPERTIES, QUATERNION_FIXED
from ._lock_profile import LockProfile, lock_profile
from ._plots import lock_profile_plot
from ._quaternion_readings import QuaternionReading, QuaternionRelabelled, relabel_quaternions
from ._replay import replay
from ._results import (
    MARGINAL,
    SEVERITIES,
    SEVERITY_MEANINGS,
    WORST_FIRST,
    CheckReport,
    PropertyResult,
    RootCause,
    parse_severities,
)
from ._root_causes import Relabelled, TargetReading, relabel
from ._runner import CheckOptions, check, check_convention, default_seqs, steps_per_convention

__all__ = [
    "FAMILIES",
    "FIXED_PROPERTIES",
    "MARGINAL",
    "WORST_FIRST",
    "LockProfile",
    "default_seqs",
    "examples_folder",
    "lock_profile",
    "lock_profile_plot",
    "steps_per_convention",
    "SEVERITIES",
    "SEVERITY_MEANINGS",
    "PROPERTIES",
    "QUATERNION_FIXED",
    "QUATERNION_PROPERTIES",
    "CheckOptions",
    "CheckReport",
    "Composer",
    "Decomposer",
    "ExampleStore",
    "Implementation",
    "Property",
    "PropertyResult",
    "QuaternionComposer",
    "QuaternionDecomposer",
    "QuaternionReading",
    "QuaternionRelabelled",
    "Reading",
    "Relabelled",
    "RootCause",
    "Target",
    "TargetError",
    "TargetReading",
    "check",
    "check_convention",
    "load_target",
    "parse_severities",
    "relabel",
    "relabel_quaternions",
    "replay",
    "strategies",
]
