"""Lazy re-exports for packages whose public names pull in heavy imports (torch, MuJoCo, the server stack)."""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from typing import Any

__all__ = ["lazy_exports"]


def lazy_exports(package: str, where: Mapping[str, str]) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """Module-level ``__getattr__`` and ``__dir__`` for ``package`` that import ``name`` from
    ``package.<where[name]>`` on first use and cache it in the package's namespace.

    >>> getattr_, dir_ = lazy_exports("telecam.geometry", {"Viewpoint": "spherical"})
    >>> getattr_("Viewpoint").__name__, dir_()
    ('Viewpoint', ['Viewpoint'])
    """
    names = sorted(where)

    def __getattr__(name: str) -> Any:
        if name not in where:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(f"{package}.{where[name]}"), name)
        vars(importlib.import_module(package))[name] = value
        return value

    def __dir__() -> list[str]:
        return names

    return __getattr__, __dir__
