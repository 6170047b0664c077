"""Shared pytest configuration: Hypothesis profiles, picked by HYPOTHESIS_PROFILE.

* ``quick``: ``make test``'s (every behaviour, in minutes): 25 examples a test;
* ``dev``: the default of a bare ``pytest``: 100 examples;
* ``ci``: ``make test-all``'s and CI's: 60 examples, derandomized, so a CI failure reproduces;
* ``thorough``: 2,000 examples, by hand before a release.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import tempfile

import pytest
from hypothesis import HealthCheck, settings

from eulerlab.properties._examples import EXAMPLES_ENV

settings.register_profile("quick", max_examples=25, deadline=None)
settings.register_profile(
    "ci", max_examples=60, deadline=None, derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("dev", max_examples=100, deadline=None)
settings.register_profile("thorough", max_examples=2000, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "dev"))


#: the folder the session's xdist workers share (tests/_reports.py keeps the corpus checks there):
#: made by the controller before it starts the workers, which inherit the variable, and removed after
SHARED = "EULERLAB_TEST_SHARED"
_OWNED = pytest.StashKey[str]()


def pytest_configure(config: pytest.Config) -> None:
    if os.environ.get("PYTEST_XDIST_WORKER") is None and SHARED not in os.environ:
        os.environ[SHARED] = tempfile.mkdtemp(prefix="eulerlab-tests-")
        config.stash[_OWNED] = os.environ[SHARED]


@pytest.fixture(autouse=True)
def _own_example_database(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> None:
    """Each test its own example database (the CLI keeps failing inputs in one, and tries them in the
    next check of the same target): a folder under the session's, made only when a check saves."""
    name = hashlib.sha1(request.node.nodeid.encode()).hexdigest()[:16]
    monkeypatch.setenv(EXAMPLES_ENV, os.path.join(os.environ.get(SHARED, tempfile.gettempdir()), "examples", name))


def pytest_unconfigure(config: pytest.Config) -> None:
    owned = config.stash.get(_OWNED, None)
    if owned is not None:
        shutil.rmtree(owned, ignore_errors=True)
        os.environ.pop(SHARED, None)

