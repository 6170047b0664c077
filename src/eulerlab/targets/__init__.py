"""Implementations under test, and how eulerlab reaches them.

* :func:`load_target` turns a spec (a file, ``module:attr``, an adapter name, ``lib:PATH``,
  ``exec:COMMAND``) or an object into a :class:`Target`; the Protocols :class:`Composer`,
  :class:`Decomposer` and :class:`Implementation` say what an implementation offers;
* the transports: Python targets run in a worker process (frames of raw arrays over pipes), ``lib:``
  targets are C-ABI shared libraries called through guarded buffers, ``exec:`` targets are programs
  speaking the line protocol (docs/PROTOCOL.md); one supervisor starts, bounds and kills every child
  process, and every transport keeps to the same rules of a finite run (each call's timeout, the
  run's deadline of :func:`run_deadline` / :func:`using_deadline`, the death budget that bounds
  restarts: calls they leave unmade raise :class:`NotRun`);
* adapter names are found through the ``eulerlab.adapters`` entry points (:func:`adapter_names`), so
  this layer imports no adapter.
"""

from ._adapter import BatchedAdapter, ScalarAdapter, require
from ._contract import (
    DIRECTIONS,
    QUATERNION_LAYOUTS,
    Adapter,
    Composer,
    Decomposer,
    Implementation,
    QuaternionComposer,
    QuaternionDecomposer,
)
from ._exec import ProcessAdapter, cache_dir, check_timeout, executable
from ._library import load_library
from ._limits import NotRun, RunDeadline, current_deadline, run_deadline, using_deadline
from ._load import EXEC_PREFIX, LIBRARY_PREFIX, CallResult, Target, TargetError, declared_ranges, load_target
from ._names import adapter_names, load_adapter
from ._rows import describe
from ._supervisor import Terminated, terminate_on_sigterm

__all__ = [
    "DIRECTIONS",
    "EXEC_PREFIX",
    "LIBRARY_PREFIX",
    "Adapter",
    "BatchedAdapter",
    "CallResult",
    "Composer",
    "Decomposer",
    "Implementation",
    "NotRun",
    "ProcessAdapter",
    "QUATERNION_LAYOUTS",
    "QuaternionComposer",
    "QuaternionDecomposer",
    "RunDeadline",
    "ScalarAdapter",
    "Target",
    "TargetError",
    "Terminated",
    "adapter_names",
    "cache_dir",
    "check_timeout",
    "current_deadline",
    "declared_ranges",
    "describe",
    "executable",
    "load_adapter",
    "load_library",
    "load_target",
    "require",
    "run_deadline",
    "terminate_on_sigterm",
    "using_deadline",
]
