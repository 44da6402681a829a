"""Command-line flags made from a config dataclass's fields, so that a setting is written once.

A field becomes a flag when its ``metadata`` has a ``help`` (``{default}`` in it is filled in;
``None``: a flag with no text);
``metavar``, ``choices`` and ``flag`` (the flag's name; by default ``--`` and the field's name
with dashes) may be given there too. The field's type decides the rest: a ``bool`` that is true
by default is a ``--no-...`` switch, one false by default a ``--...`` switch (with
``negatable``, both ``--name`` and ``--no-name``); ``int``,
``float``, ``str`` and ``Path`` take one value (``None`` allowed where the type says so); a
``tuple[str, ...]`` takes a comma-separated list. :func:`config_kwargs` reads the values back.

>>> import argparse
>>> from dataclasses import dataclass, field
>>> @dataclass
... class C:
...     n: int = field(default=2, metadata={"help": "how many (default {default})"})
...     fast: bool = field(default=True, metadata={"help": "slowly"})
...     hidden: float = 1.0
>>> p = argparse.ArgumentParser()
>>> add_config_flags(p, C)
>>> config_kwargs(C, p.parse_args(["--n", "3", "--no-fast"]))
{'n': 3, 'fast': False}
"""

from __future__ import annotations

import argparse
import dataclasses
import types
import typing
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

__all__ = ["add_config_flags", "comma_list", "config_kwargs", "flag_fields"]


def comma_list(text: str) -> tuple[str, ...]:
    """``"a, b"`` as ``("a", "b")``.

    >>> comma_list("manual, auto")
    ('manual', 'auto')
    """
    return tuple(c.strip() for c in text.split(","))


def flag_fields(cls: type) -> list[dataclasses.Field[Any]]:
    """The fields of dataclass ``cls`` that are flags (those with a ``help``), in order."""
    return [f for f in dataclasses.fields(cls) if "help" in f.metadata]


def _value_type(hint: Any) -> Any:
    """The type a flag's value is parsed as, given the field's type hint (``X | None`` gives ``X``)."""
    if isinstance(hint, types.UnionType) or typing.get_origin(hint) is typing.Union:
        (hint,) = [a for a in typing.get_args(hint) if a is not type(None)]
    if typing.get_origin(hint) is tuple:
        return comma_list
    if hint in (int, float, str):
        return hint
    if hint is Path:
        return Path
    raise TypeError(f"config flags: no flag for a field of type {hint!r}")


def add_config_flags(
    parser: argparse.ArgumentParser,
    cls: type,
    *,
    choices: Mapping[str, Sequence[str]] | None = None,
    skip: Sequence[str] = (),
) -> None:
    """Add a flag for each of ``cls``'s flag fields (see the module docstring) but those named in
    ``skip``; ``choices``: a field's valid values, where the CLI knows them better than the field."""
    hints = typing.get_type_hints(cls)
    for f in flag_fields(cls):
        if f.name in skip:
            continue
        meta = f.metadata
        default = None if f.default is dataclasses.MISSING else f.default  # a required field: None when not given
        help_ = None if meta["help"] is None else str(meta["help"]).format(default=default)  # None: no text
        kwargs: dict[str, Any] = {"dest": f.name, "help": help_}
        if hints[f.name] is bool and meta.get("negatable"):  # --name and --no-name
            parser.add_argument(f"--{f.name.replace('_', '-')}", action=argparse.BooleanOptionalAction,
                                default=default, **kwargs)  # fmt: skip
            continue
        if hints[f.name] is bool:
            flag = meta.get("flag", f"--no-{f.name.replace('_', '-')}" if default else f"--{f.name.replace('_', '-')}")
            parser.add_argument(flag, action="store_false" if default else "store_true", **kwargs)
            continue
        flag = meta.get("flag", f"--{f.name.replace('_', '-')}")
        kwargs.update(type=_value_type(hints[f.name]), default=default)
        for key in ("metavar", "choices"):
            if key in meta:
                kwargs[key] = meta[key]
        if choices is not None and f.name in choices:
            kwargs["choices"] = tuple(choices[f.name])
        parser.add_argument(flag, **kwargs)


def config_kwargs(cls: type, args: argparse.Namespace, *, skip: Sequence[str] = ()) -> dict[str, Any]:
    """The flag fields' values in ``args`` (parsed by a parser that :func:`add_config_flags` made)."""
    return {f.name: getattr(args, f.name) for f in flag_fields(cls) if f.name not in skip}
