"""Wheel build hook: compiles eulerlab's C kernels (src/eulerlab/_ckernels/build.py) into the wheel.

With a C compiler the wheel is platform-specific and carries ``libeulerlab_kernels.so``; without
one the build goes on as a pure-Python wheel (eulerlab then runs its numpy kernels) and says why.
Editable installs build the library in place, next to ``kernels.c``.
"""

from __future__ import annotations

import importlib.util
import sysconfig
from pathlib import Path
from typing import Any

from hatchling.builders.hooks.plugin.interface import BuildHookInterface

BUILD_SCRIPT = Path(__file__).resolve().parent / "src" / "eulerlab" / "_ckernels" / "build.py"


class CKernelsHook(BuildHookInterface):  # type: ignore[misc]
    PLUGIN_NAME = "custom"

    def initialize(self, version: str, build_data: dict[str, Any]) -> None:
        spec = importlib.util.spec_from_file_location("eulerlab_ckernels_build", BUILD_SCRIPT)
        if spec is None or spec.loader is None:
            raise RuntimeError(f"cannot import the kernels' build script {BUILD_SCRIPT}")
        build = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(build)
        ok, message = build.build()
        if not ok:
            self.app.display_warning(message)
            return
        self.app.display_info(message)
        build_data["artifacts"].append(str(build.LIBRARY.relative_to(Path(self.root))))
        build_data["pure_python"] = False
        # one library serves every Python version (plain C ABI, loaded with ctypes)
        build_data["tag"] = "py3-none-" + sysconfig.get_platform().replace("-", "_").replace(".", "_")
