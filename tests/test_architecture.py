"""The house (docs/ARCHITECTURE.md): what each home costs to import, and which module paths are public.

The import layers themselves are an import-linter contract checked by ``make lint``; these tests
guard what the contract cannot see: heavy libraries pulled in by a light import, and internals
that look public.
"""

from __future__ import annotations

import json
import pkgutil
import subprocess
import sys

import pytest

import eulerlab

HEAVY = ("hypothesis", "jax", "dask", "distributed", "matplotlib", "zarr", "pyarrow", "emcee", "nlopt")

#: module -> the heavy libraries importing it must not load (each is imported only where it is used)
MUST_NOT_LOAD = {
    "eulerlab": HEAVY,
    "eulerlab.fitting": ("hypothesis", "distributed", "matplotlib", "zarr", "pyarrow"),
    "eulerlab.properties": ("jax", "dask", "distributed", "matplotlib", "zarr", "pyarrow", "emcee", "nlopt"),
    "eulerlab.targets": HEAVY,
    "eulerlab.io": HEAVY,
    "eulerlab.adapters": HEAVY,
    "eulerlab.cli": HEAVY,  # `eulerlab --help` answers without the engine or jax
}

#: the module paths without a leading underscore: each is documented (docs/ARCHITECTURE.md)
PUBLIC_MODULES = {
    "eulerlab.adapters",
    "eulerlab.adapters.fixes",
    "eulerlab.adapters.templates",
    "eulerlab.ambiguity",
    "eulerlab.cli",
    "eulerlab.conformance",
    "eulerlab.conventions",
    "eulerlab.errors",
    "eulerlab.examples",
    "eulerlab.examples.notes_formula",
    "eulerlab.fitting",
    "eulerlab.io",
    "eulerlab.oracle",
    "eulerlab.properties",
    "eulerlab.properties.pytest_plugin",
    "eulerlab.properties.strategies",
    "eulerlab.so3",
    # the pytest files of the catalogue (pytest --pyargs eulerlab.suites), one per family
    "eulerlab.suites",
    *(f"eulerlab.suites.test_{family}" for family in ("continuity", "convention", "precision", "range", "robustness",
                                                     "round_trip", "uniqueness", "validity")),
    "eulerlab.targets",
}


def _loaded_after_import(module: str) -> list[str]:
    code = (f"import json, sys; import {module}; "
            f"print(json.dumps(sorted({{m.split('.')[0] for m in sys.modules}})))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True)
    return json.loads(out.stdout)


@pytest.mark.parametrize("module", sorted(MUST_NOT_LOAD))
def test_importing_a_home_loads_no_heavy_library_it_does_not_need(module: str) -> None:
    loaded = set(_loaded_after_import(module))
    pulled = sorted(loaded & set(MUST_NOT_LOAD[module]))
    assert not pulled, f"import {module} should load none of {MUST_NOT_LOAD[module]}, but loaded {pulled}"


def test_every_module_path_that_looks_public_is_meant_to_be() -> None:
    found = {info.name for info in pkgutil.walk_packages(eulerlab.__path__, "eulerlab.")
             if not any(part.startswith("_") for part in info.name.split("."))}
    assert found == PUBLIC_MODULES, (f"public-looking modules should be {sorted(PUBLIC_MODULES)}; "
                                     f"new: {sorted(found - PUBLIC_MODULES)}, gone: {sorted(PUBLIC_MODULES - found)}")
