"""Every simulated operator by name, in three kinds: the project's styles, which features and
defaults were designed on; the tuning families, which the model may be tuned on
(:mod:`telecam.operators.tuning`); and the frozen families, which nothing is ever tuned on
(:mod:`telecam.operators.frozen`).

A table that reports a method names the kinds apart: the styles measure the fit to the
operators telecam was built around, the tuning families what tuning reached, the frozen
families measure the method.
"""

from __future__ import annotations

from collections.abc import Iterator

from telecam.data.record import ControlSequence
from telecam.errors import ConfigError, UnknownChoiceError

__all__ = [
    "frozen_names",
    "is_frozen",
    "is_tuning",
    "iter_operator",
    "operator_names",
    "summaries",
    "tuning_names",
]


def frozen_names() -> list[str]:
    """The frozen families' names (never tuned on)."""
    from telecam.operators.frozen import FAMILIES

    return list(FAMILIES)


def tuning_names() -> list[str]:
    """The tuning families' names (the model may be tuned on them)."""
    from telecam.operators.tuning import FAMILIES

    return list(FAMILIES)


def operator_names() -> list[str]:
    """Every operator name ``telecam generate --style`` takes: the styles, the tuning families,
    then the frozen families."""
    from telecam.operators.style import STYLES

    return [*STYLES, *tuning_names(), *frozen_names()]


def is_frozen(name: str) -> bool:
    """Whether ``name`` is a frozen family (an unknown name is an error listing the choices).

    >>> is_frozen("steady"), is_frozen("economy")
    (False, True)
    """
    if name not in operator_names():
        raise UnknownChoiceError("operator", name, operator_names())
    return name in frozen_names()


def is_tuning(name: str) -> bool:
    """Whether ``name`` is a tuning family (an unknown name is an error listing the choices).

    >>> is_tuning("wrist"), is_tuning("steady"), is_tuning("economy")
    (True, False, False)
    """
    if name not in operator_names():
        raise UnknownChoiceError("operator", name, operator_names())
    return name in tuning_names()


def summaries() -> list[str]:
    """One line per operator, the tuning and the frozen families marked."""
    from telecam.operators.frozen import FAMILIES
    from telecam.operators.style import STYLES
    from telecam.operators.tuning import FAMILIES as TUNING

    return (
        [s.summary() for s in STYLES.values()]
        + [f"{f.name} (tuning): {f.summary}" for f in TUNING.values()]
        + [f"{f.name} (frozen): {f.summary}" for f in FAMILIES.values()]
    )


def iter_operator(name: str, n: int, seed: int, *, start: int = 0) -> Iterator[ControlSequence]:
    """Records ``start .. n - 1`` of operator ``name`` (a style, a tuning or a frozen family),
    each depending only on ``seed`` and its index."""
    if is_frozen(name) or is_tuning(name):
        from telecam.operators.frozen import generate_one as frozen_one
        from telecam.operators.tuning import generate_one as tuning_one

        one = frozen_one if is_frozen(name) else tuning_one
        if isinstance(start, bool) or not isinstance(start, int) or not 0 <= start <= n:
            raise ConfigError(f"generate: start must be an integer in [0, n={n}], got {start!r}")
        for i in range(start, n):
            yield one(name, seed, i)
        return
    from telecam.operators.simulate import iter_generate

    yield from iter_generate(n, seed, name, start=start)
