"""Cache key of a simulation: a digest of exactly the inputs the engine's result depends on.

The engine reads a voxel's phase offset only where the voxel actuates (its material has a nonzero
CTE and thermal actuation is on), and only as a float32 (MODEL.md 6.7; ``phi_`` in setup.cpp). Two
controllers that agree on the float32 offsets of a body's active voxels therefore give bit-identical
results, however they differ on passive and empty sites: keying a cache on these bytes saves
simulations without changing any result. The physics parameters are not part of the key: a cache
belongs to one parameter set.
"""

from __future__ import annotations

import hashlib

import numpy as np

from softcoevo.physics.params import PhysicsParams

__all__ = ["actuated_ids", "result_key"]


def actuated_ids(params: PhysicsParams) -> np.ndarray:
    """Material ids whose voxels actuate under `params` (empty when thermal actuation is off)."""
    if not params.temp_enabled:
        return np.zeros(0, dtype=np.uint8)
    return np.array(sorted(m.id for m in params.materials if m.cte != 0.0), dtype=np.uint8)


KEY_BYTES = 16
"""The length of a :func:`result_key` (a 128-bit BLAKE2b digest)."""


def result_key(*, materials: np.ndarray, offsets: np.ndarray, actuated: np.ndarray) -> bytes:
    """128-bit BLAKE2b digest of (shape, uint8 materials, float32 offsets at actuated voxels).

    `actuated` is :func:`actuated_ids` of the parameters the cache is used with. Offsets elsewhere
    are written as 0; a non-finite offset on a non-empty site (which the engine rejects) keeps the
    raw float64 bytes of every offset in the key, so such a body never shares a key with a valid one.
    """
    m = np.ascontiguousarray(materials, dtype=np.uint8)
    o = np.asarray(offsets, dtype=np.float64)
    if o.shape != m.shape:
        raise ValueError(f"offsets: expected the shape of materials {m.shape}, got {o.shape}")
    h = hashlib.blake2b(digest_size=KEY_BYTES)
    h.update(np.asarray(m.shape, dtype=np.int64).tobytes())
    h.update(m.tobytes())
    if not np.isfinite(o).all() and not np.isfinite(o[m != 0]).all():
        h.update(b"raw")
        h.update(np.ascontiguousarray(o).tobytes())
        return h.digest()
    lut = np.zeros(256, dtype=bool)
    lut[np.asarray(actuated, dtype=np.uint8)] = True
    with np.errstate(over="ignore", invalid="ignore"):  # float32 overflow gives inf, as the engine's cast
        o32 = np.where(lut[m], o, 0.0).astype(np.float32)  # +0.0 at every site that does not actuate
    h.update(o32.tobytes())
    return h.digest()
