"""The property suites: point them at any Euler implementation and learn where it breaks.

* :func:`load_target` loads an implementation under test (file, ``module:attr``, adapter name);
* :func:`check` runs the whole catalogue (:data:`PROPERTIES` and the fixed-input properties) and
  returns a :class:`CheckReport`;
* :mod:`eulerlab.properties.strategies` has the singularity-aware Hypothesis strategies.
"""

from . import strategies
from .catalogue import FAMILIES, PROPERTIES, Property
from .contract import Composer, Decomposer, Implementation
from .results import SEVERITIES, CheckReport, PropertyResult, RootCause, parse_severities
from .runner import CheckOptions, check, check_convention
from .target import Target, TargetError, load_target

__all__ = [
    "FAMILIES",
    "SEVERITIES",
    "PROPERTIES",
    "CheckOptions",
    "CheckReport",
    "Composer",
    "Decomposer",
    "Implementation",
    "Property",
    "PropertyResult",
    "RootCause",
    "Target",
    "TargetError",
    "check",
    "check_convention",
    "load_target",
    "parse_severities",
    "strategies",
]
