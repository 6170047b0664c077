"""The jax path: jax in, jax out, under jit / vmap / grad, float32 by default and float64 with x64."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import eulerlab
from eulerlab import ambiguity, so3
from eulerlab.conventions import SEQUENCES

SEQS = ["ZYX", "xyz", "ZXZ", "yxy", "XZ"]


@pytest.mark.parametrize("seq", SEQS)
def test_jax_in_jax_out_float32(seq: str) -> None:
    n = eulerlab.convention(seq).n_axes
    a = jnp.asarray(np.random.default_rng(0).uniform(-1, 1, (100, n)), dtype=jnp.float32)
    m = eulerlab.compose(a, seq)
    assert isinstance(m, jax.Array) and m.dtype == jnp.float32
    back = eulerlab.decompose(m, seq)
    assert isinstance(back, jax.Array) and back.dtype == jnp.float32
    assert float(jnp.max(jnp.abs(eulerlab.compose(back, seq) - m))) <= 1e-6


@pytest.mark.parametrize("seq", SEQUENCES)
def test_jax_float64_matches_numpy(seq: str) -> None:
    m = so3.random_rotations(500, seed=1)
    with jax.enable_x64(True):
        got = eulerlab.decompose(jnp.asarray(m), seq)
        assert got.dtype == jnp.float64
        np.testing.assert_allclose(np.asarray(got), eulerlab.decompose(m, seq), atol=4e-15)
        recon = eulerlab.compose(got, seq)
        assert float(jnp.max(jnp.abs(recon - m))) <= 1.5e-15


def test_numpy_input_does_not_touch_the_jax_config() -> None:
    eulerlab.decompose(so3.random_rotations(3, seed=0), "ZYX")
    assert not jax.config.jax_enable_x64


@pytest.mark.parametrize("seq", SEQS)
def test_jit_and_vmap(seq: str) -> None:
    n = eulerlab.convention(seq).n_axes
    a = jnp.asarray(np.random.default_rng(2).uniform(-1, 1, (64, n)), dtype=jnp.float32)
    f = jax.jit(lambda x: eulerlab.decompose(eulerlab.compose(x, seq), seq))
    g = jax.vmap(lambda x: eulerlab.decompose(eulerlab.compose(x, seq), seq))
    np.testing.assert_allclose(np.asarray(f(a)), np.asarray(g(a)), atol=1e-6)
    np.testing.assert_allclose(np.asarray(f(a)), ambiguity.canonicalize(np.asarray(a), seq), atol=3e-6)


def test_jit_turns_invalid_rows_into_nan() -> None:
    m = jnp.asarray(np.stack([np.eye(3), -np.eye(3)]), dtype=jnp.float32)
    out = jax.jit(lambda x: eulerlab.decompose(x, "ZYX"))(m)
    assert np.isfinite(np.asarray(out[0])).all() and np.isnan(np.asarray(out[1])).all()
    with pytest.raises(ValueError, match="reflection"):
        eulerlab.decompose(m, "ZYX")  # concrete values are checked like numpy


@pytest.mark.parametrize("seq", SEQS)
def test_grad_is_finite_away_from_the_lock(seq: str) -> None:
    n = eulerlab.convention(seq).n_axes
    target = eulerlab.compose(jnp.asarray([0.3, 0.8, -0.5][:n] if n > 1 else [0.3]), seq)

    def loss(x: jax.Array) -> jax.Array:
        return jnp.sum(eulerlab.decompose(eulerlab.compose(x, seq) @ target, seq) ** 2)

    x = jnp.asarray([0.1, 0.4, 0.2][:n])
    grad = jax.grad(loss)(x)
    assert np.isfinite(np.asarray(grad)).all(), f"grad = {grad}"
    # compare with a finite difference
    eps = 1e-3
    fd = [(loss(x + eps * e) - loss(x - eps * e)) / (2 * eps) for e in jnp.eye(n)]
    np.testing.assert_allclose(np.asarray(grad), np.asarray(fd), rtol=2e-2, atol=1e-3)


def test_so3_exp_log_jax_grad_at_zero() -> None:
    g = jax.grad(lambda w: jnp.sum(so3.exp(w)[0]))(jnp.zeros(3))
    assert np.isfinite(np.asarray(g)).all()
    r = so3.exp(jnp.asarray([0.1, -0.2, 0.3]))
    np.testing.assert_allclose(np.asarray(so3.log(r)), [0.1, -0.2, 0.3], atol=1e-6)
