"""Every simulated operator by name: the project's styles, which features and defaults were
designed on, and the frozen families, which nothing is ever tuned on (:mod:`telecam.operators.frozen`).

A table that reports a method names both kinds apart: the styles measure the fit to the
operators telecam was built around, the frozen families measure the method.
"""

from __future__ import annotations

from collections.abc import Iterator

from telecam.data.record import ControlSequence
from telecam.errors import ConfigError, UnknownChoiceError

__all__ = ["frozen_names", "is_frozen", "iter_operator", "operator_names", "summaries"]


def frozen_names() -> list[str]:
    """The frozen families' names (never tuned on)."""
    from telecam.operators.frozen import FAMILIES

    return list(FAMILIES)


def operator_names() -> list[str]:
    """Every operator name ``telecam generate --style`` takes: the styles, then the frozen families."""
    from telecam.operators.style import STYLES

    return [*STYLES, *frozen_names()]


def is_frozen(name: str) -> bool:
    """Whether ``name`` is a frozen family (an unknown name is an error listing the choices).

    >>> is_frozen("steady"), is_frozen("economy")
    (False, True)
    """
    if name not in operator_names():
        raise UnknownChoiceError("operator", name, operator_names())
    return name in frozen_names()


def summaries() -> list[str]:
    """One line per operator, the frozen families marked."""
    from telecam.operators.frozen import FAMILIES
    from telecam.operators.style import STYLES

    return [s.summary() for s in STYLES.values()] + [f"{f.name} (frozen): {f.summary}" for f in FAMILIES.values()]


def iter_operator(name: str, n: int, seed: int, *, start: int = 0) -> Iterator[ControlSequence]:
    """Records ``start .. n - 1`` of operator ``name`` (a style or a frozen family), each
    depending only on ``seed`` and its index."""
    if is_frozen(name):
        from telecam.operators.frozen import generate_one

        if isinstance(start, bool) or not isinstance(start, int) or not 0 <= start <= n:
            raise ConfigError(f"generate: start must be an integer in [0, n={n}], got {start!r}")
        for i in range(start, n):
            yield generate_one(name, seed, i)
        return
    from telecam.operators.simulate import iter_generate

    yield from iter_generate(n, seed, name, start=start)
