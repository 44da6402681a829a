"""The candidate set V: points spread uniformly on the unit sphere (Fibonacci lattice)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from telecam.errors import ConfigError
from telecam.geometry.region import DEFAULT_REGION, FeasibleRegion
from telecam.geometry.spherical import directions_to_spherical

__all__ = ["DEFAULT_CANDIDATES", "CandidateSet", "fibonacci_sphere"]

DEFAULT_CANDIDATES = 2000
"""Points on the whole sphere, of which the feasible region keeps about 13 %."""


def fibonacci_sphere(n: int) -> NDArray[np.float64]:
    """``n`` unit vectors, shape ``(n, 3)``, spread near-uniformly over the sphere.

    >>> p = fibonacci_sphere(100)
    >>> p.shape, bool(np.allclose(np.linalg.norm(p, axis=1), 1.0))
    ((100, 3), True)
    """
    if n < 1:
        raise ConfigError(f"need at least 1 candidate, got {n}")
    i = np.arange(n, dtype=np.float64) + 0.5
    z = 1.0 - 2.0 * i / n
    golden = np.pi * (3.0 - np.sqrt(5.0))
    a = golden * i
    s = np.sqrt(np.clip(1.0 - z * z, 0.0, 1.0))
    return np.stack([s * np.cos(a), s * np.sin(a), z], axis=1)


@dataclass(frozen=True)
class CandidateSet:
    """The candidate viewpoints: ``n_sphere`` Fibonacci points restricted to ``region``.

    ``directions`` (shape ``(M, 3)``, world-aligned unit vectors from the target)
    and ``theta``/``phi`` (radians, shape ``(M,)``) hold the feasible subset.
    """

    n_sphere: int = DEFAULT_CANDIDATES
    region: FeasibleRegion = DEFAULT_REGION

    def __post_init__(self) -> None:
        if self.n_sphere < 1:
            raise ConfigError(f"n_sphere must be >= 1, got {self.n_sphere}")
        if len(self) == 0:
            raise ConfigError(f"no candidate of {self.n_sphere} lies in {self.region}")

    @cached_property
    def _all(self) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        d = fibonacci_sphere(self.n_sphere)
        t, p, _ = directions_to_spherical(d)
        keep = self.region.contains(t, p)
        return d[keep], t[keep], p[keep]

    @property
    def directions(self) -> NDArray[np.float64]:
        return self._all[0]

    @property
    def theta(self) -> NDArray[np.float64]:
        return self._all[1]

    @property
    def phi(self) -> NDArray[np.float64]:
        return self._all[2]

    def __len__(self) -> int:
        return int(self._all[0].shape[0])
