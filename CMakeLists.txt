# eulerlab's compiled kernels: src/eulerlab/_ckernels/kernels.c as a plain C shared library (no Python
# headers: eulerlab loads it with ctypes, so one wheel serves every Python 3 and the tag is py3-none).
#
# Built by scikit-build-core for `pip install` and `python -m build` (pyproject.toml), and by hand or by
# `make` with plain CMake:
#
#     cmake -S . -B build/kernels && cmake --build build/kernels
#
# Where the library goes: in a wheel, next to the package's `_ckernels/__init__.py`; in an editable
# install and a plain CMake build, into the source tree (src/eulerlab/_ckernels/), where the package
# imported from src/ looks for it.
#
# Without a C compiler nothing is built and the wheel carries no library: eulerlab then runs its
# numpy kernels, which give the same results (src/eulerlab/_ckernels/__init__.py).
cmake_minimum_required(VERSION 3.15...3.31)
project(eulerlab_kernels LANGUAGES NONE)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)  # -O3 (scikit-build-core sets it too); Debug: -O0, quick to compile
endif()

set(KERNELS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/src/eulerlab/_ckernels")

include(CheckLanguage)
check_language(C)
if(NOT CMAKE_C_COMPILER)
  message(WARNING "eulerlab: no C compiler found, so no compiled kernels: eulerlab will run its numpy kernels")
  return()
endif()
enable_language(C)

add_library(eulerlab_kernels SHARED "${KERNELS_DIR}/kernels.c")
# libeulerlab_kernels.so (.dylib, .dll): the name the loader looks for on every platform
set_target_properties(eulerlab_kernels PROPERTIES PREFIX "lib" C_VISIBILITY_PRESET hidden)

# The first 16 hex digits of the source's sha256, built in and checked on load against the kernels.c
# beside the package (_ckernels.source_hash): a library built from another source is refused.
# (reconfigured whenever kernels.c changes, so that the hash follows the source)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${KERNELS_DIR}/kernels.c")
file(SHA256 "${KERNELS_DIR}/kernels.c" source_sha256)
string(SUBSTRING "${source_sha256}" 0 16 source_hash)
target_compile_definitions(eulerlab_kernels PRIVATE "EL_SOURCE_HASH=\"${source_hash}\"")

if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  # IEEE semantics: no fused multiply-adds (results do not depend on the CPU or the clone picked);
  # -fno-math-errno and -fno-trapping-math only let the loops vectorise (no value changes)
  target_compile_options(eulerlab_kernels PRIVATE -ffp-contract=off -fno-math-errno -fno-trapping-math)
  # kernels.c clones its loops for x86-64-v4 / v3 / baseline (GCC on x86-64 Linux) and the loader picks
  # one per CPU; a toolchain that cannot build or link the clones gets the baseline only
  include(CheckCSourceCompiles)
  check_c_source_compiles([[
    __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"))) int f(int x) { return x + 1; }
    int main(void) { return f(-1); }
  ]] EULERLAB_TARGET_CLONES)
  if(NOT EULERLAB_TARGET_CLONES)
    target_compile_definitions(eulerlab_kernels PRIVATE EULERLAB_NO_CLONES)
  endif()
endif()

find_library(MATH_LIBRARY m)
if(MATH_LIBRARY)
  target_link_libraries(eulerlab_kernels PRIVATE "${MATH_LIBRARY}")
endif()

if(SKBUILD AND NOT SKBUILD_STATE STREQUAL "editable")
  install(TARGETS eulerlab_kernels LIBRARY DESTINATION eulerlab/_ckernels RUNTIME DESTINATION eulerlab/_ckernels)
else()
  set_target_properties(eulerlab_kernels PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${KERNELS_DIR}"
                        RUNTIME_OUTPUT_DIRECTORY "${KERNELS_DIR}")
endif()
