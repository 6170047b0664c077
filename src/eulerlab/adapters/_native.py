"""The adapters for libraries in other languages, and how to build them.

Sources live in ``native/<toolchain>/``; ``eulerlab adapters build NAME`` copies them to the cache
(:func:`eulerlab.targets._exec.cache_dir`) and builds them with the ordinary toolchain (npm,
cargo, g++ against Debian's libeigen3-dev / libglm-dev, mvn). A build is redone only when the
sources change.
"""

from __future__ import annotations

import hashlib
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

from ..conventions import PROPER_EULER, TAIT_BRYAN
from ..targets import ProcessAdapter, cache_dir

__all__ = ["NATIVE", "TOOLCHAINS", "Toolchain", "build", "status"]

SOURCES = Path(__file__).parent / "native"
_INTRINSIC_12 = TAIT_BRYAN + PROPER_EULER
_EXTRINSIC_12 = tuple(s.lower() for s in _INTRINSIC_12)


@dataclass(frozen=True)
class Toolchain:
    """How one language's adapters are built and run."""

    name: str
    commands: tuple[str, ...]  # executables that must be on PATH
    files: tuple[str, ...]  # sources (files or folders) under native/<name>/
    steps: tuple[tuple[str, ...], ...]
    run: tuple[str, ...]
    headers: tuple[str, ...] = ()  # files that must exist (Debian -dev packages)
    hint: str = ""

    @property
    def build_dir(self) -> Path:
        """Where this adapter is built: ``$EULERLAB_CACHE/adapters/<name>`` (default cache ``~/.cache/eulerlab``)."""
        return cache_dir() / self.name

    def missing(self) -> list[str]:
        """What is missing to build: commands and headers."""
        return [c for c in self.commands if shutil.which(c) is None] + [h for h in self.headers if not Path(h).exists()]

    def digest(self) -> str:
        """SHA-256 of the adapter's sources and build recipe: a change rebuilds it."""
        h = hashlib.sha256()
        for name in self.files:
            path = SOURCES / self.name / name
            for f in sorted(path.rglob("*")) if path.is_dir() else [path]:
                if f.is_file():
                    h.update(f.relative_to(SOURCES).as_posix().encode())
                    h.update(f.read_bytes())
        return h.hexdigest()

    def built(self) -> bool:
        """True when the build directory holds a build of the current sources."""
        stamp = self.build_dir / ".eulerlab-build"
        return stamp.exists() and stamp.read_text() == self.digest()


TOOLCHAINS: dict[str, Toolchain] = {
    t.name: t
    for t in [
        Toolchain("js", ("node", "npm"), ("package.json", "adapter.js"),
                  (("npm", "install", "--no-audit", "--no-fund", "--silent"),), ("node", "{build}/adapter.js"),
                  hint="install Node.js and npm"),
        Toolchain("rust", ("cargo",), ("Cargo.toml", "src"), (("cargo", "build", "--release", "-q"),),
                  ("{build}/target/release/eulerlab-rust-adapters",), hint="install Rust (rustup)"),
        Toolchain("cpp", ("g++",), ("adapter.cpp",),
                  (("g++", "-O2", "-std=c++17", "-I/usr/include/eigen3", "-o", "adapter", "adapter.cpp"),),
                  ("{build}/adapter",), headers=("/usr/include/eigen3/Eigen/Geometry", "/usr/include/glm/glm.hpp"),
                  hint="apt-get install g++ libeigen3-dev libglm-dev"),
        Toolchain("java", ("mvn", "java"), ("pom.xml", "src"), (("mvn", "-q", "-B", "package", "-DskipTests"),),
                  ("java", "-cp", "{build}/target/classes:{build}/target/dependency/*", "Adapter"),
                  hint="install a JDK and Maven"),
    ]
}


def _adapter(name: str, toolchain: str, conventions: tuple[str, ...], **kw: object) -> ProcessAdapter:
    t = TOOLCHAINS[toolchain]
    return ProcessAdapter(convention=conventions[0], conventions=conventions, name=name, language=toolchain,
                          argv=(*t.run, name), build_dir=str(t.build_dir), **kw)  # type: ignore[arg-type]


#: the ops of an adapter of a library's quaternion path
_QUATERNION_OPS = ("from_quaternion", "to_quaternion")

#: adapter name -> adapter (its library's conventions, mapped as its documentation says)
NATIVE: dict[str, ProcessAdapter] = {
    a.name: a
    for a in [
        _adapter("three", "js", TAIT_BRYAN),  # Euler(x, y, z, "ZYX") is R = Rz Ry Rx
        _adapter("gl-matrix", "js", TAIT_BRYAN, ops=("compose",), degrees=True),  # quat.fromEuler(.., "zyx")
        # Quaternion.RotationYawPitchRoll / toEulerAngles = Ry Rx Rz; RotationAlphaBetaGamma = Rz(g) Rx(b) Rz(a)
        _adapter("babylonjs", "js", ("YXZ", "zxz")),
        # Quat.setFromEulerAngles(ex, ey, ez) / getEulerAngles, degrees, documented as "intrinsic XYZ" (its code
        # builds qz qy qx, extrinsic xyz: the suite reports that as the root cause; docs/LIBRARIES.md)
        _adapter("playcanvas", "js", ("XYZ",), degrees=True),
        _adapter("cannon-es", "js", ("YZX",)),  # setFromEuler(x, y, z, "YZX") / toEuler, the only order it decodes
        _adapter("cannon-es-compose", "js", TAIT_BRYAN, ops=("compose",)),  # setFromEuler(x, y, z, "ABC"): R_A R_B R_C
        # the same libraries' quaternion paths (Euler.setFromQuaternion, toEulerAngles, getEulerAngles,
        # toEuler, and their inverses), quaternions as (x, y, z, w): rows of their own in the matrix
        _adapter("three-quaternion", "js", TAIT_BRYAN, ops=_QUATERNION_OPS, quaternion_layout="xyzw"),
        _adapter("babylonjs-quaternion", "js", ("YXZ", "zxz"), ops=_QUATERNION_OPS, quaternion_layout="xyzw"),
        _adapter("playcanvas-quaternion", "js", ("XYZ", "xyz"), degrees=True, ops=_QUATERNION_OPS,
                 quaternion_layout="xyzw"),  # "XYZ" as documented, "xyz" as computed
        _adapter("cannon-es-quaternion", "js", ("YZX",), ops=_QUATERNION_OPS, quaternion_layout="xyzw"),
        _adapter("glam", "rust", _INTRINSIC_12 + _EXTRINSIC_12),  # EulerRot::ZYX (intrinsic), ZYXEx
        _adapter("nalgebra", "rust", _INTRINSIC_12 + _EXTRINSIC_12),  # euler_angles_ordered; "xyz": rpy API
        _adapter("cgmath", "rust", ("XYZ",)),  # Matrix3::from(Euler { x, y, z }) = Rx Ry Rz
        # their quaternion paths: DQuat::to_euler / from_euler; UnitQuaternion::from_quaternion(..).euler_angles /
        # from_euler_angles (roll, pitch, yaw only); Euler::from(Quaternion) / Quaternion::from(Euler)
        _adapter("glam-quaternion", "rust", _INTRINSIC_12 + _EXTRINSIC_12, ops=_QUATERNION_OPS,
                 quaternion_layout="xyzw"),
        _adapter("nalgebra-quaternion", "rust", ("xyz",), ops=_QUATERNION_OPS, quaternion_layout="xyzw"),
        _adapter("cgmath-quaternion", "rust", ("XYZ",), ops=_QUATERNION_OPS, quaternion_layout="xyzw"),
        _adapter("eigen", "cpp", _INTRINSIC_12),  # eulerAngles(i, j, k): R = R_i R_j R_k
        _adapter("eigen-unsupported", "cpp", _INTRINSIC_12),  # EulerAngles<double, EulerSystemZYX>
        _adapter("glm", "cpp", _INTRINSIC_12),  # eulerAngleZYX / extractEulerAngleZYX
        # their quaternion paths: Quaterniond::toRotationMatrix().eulerAngles / a product of AngleAxis;
        # glm::eulerAngles(dquat) = (pitch, yaw, roll) / dquat(dvec3): q_z q_y q_x
        _adapter("eigen-quaternion", "cpp", _INTRINSIC_12, ops=_QUATERNION_OPS, quaternion_layout="xyzw"),
        _adapter("glm-quaternion", "cpp", ("xyz",), ops=_QUATERNION_OPS, quaternion_layout="xyzw"),
        _adapter("joml", "java", ("XYZ", "ZYX", "YXZ")),  # rotateZYX / getEulerAnglesZYX
        # its quaternion path: Quaterniond.getEulerAnglesZYX / rotationZYX
        _adapter("joml-quaternion", "java", ("XYZ", "ZYX", "YXZ"), ops=_QUATERNION_OPS, quaternion_layout="xyzw"),
        # Rotation(RotationOrder.XYZ, VECTOR_OPERATOR, a1, a2, a3): a1 about X, then a2 about the new Y, ...
        _adapter("commons-math", "java", _INTRINSIC_12),
    ]
}


def status(name: str) -> str:
    """``"available"``, ``"not built: ..."`` or ``"unavailable: ..."`` for a native adapter."""
    t = TOOLCHAINS[NATIVE[name].language]
    if t.built():
        return "available"
    missing = t.missing()
    if missing:
        return f"unavailable: missing {', '.join(missing)} ({t.hint})"
    return f"not built: run `eulerlab adapters build {name}`"


def build(name: str, log: object = None) -> Path:
    """Build the toolchain of adapter ``name`` into the cache (no-op when up to date)."""
    t = TOOLCHAINS[NATIVE[name].language]
    missing = t.missing()
    if missing:
        raise RuntimeError(f"cannot build {name}: missing {', '.join(missing)} ({t.hint})")
    if t.built():
        return t.build_dir
    t.build_dir.mkdir(parents=True, exist_ok=True)
    for f in t.files:
        src, dst = SOURCES / t.name / f, t.build_dir / f
        if src.is_dir():
            shutil.copytree(src, dst, dirs_exist_ok=True)
        else:
            shutil.copy2(src, dst)
    for step in t.steps:
        proc = subprocess.run(step, cwd=t.build_dir, capture_output=True, text=True)
        if proc.returncode != 0:
            raise RuntimeError(f"building {name} failed at `{' '.join(step)}`:\n{(proc.stdout + proc.stderr)[-3000:]}")
    (t.build_dir / ".eulerlab-build").write_text(t.digest())
    return t.build_dir
