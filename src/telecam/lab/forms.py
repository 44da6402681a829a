"""The building blocks of the study's forms: seven-point items, questionnaires, survey fields.

The instruments themselves (NASA-TLX, the control-experience statements, the demographic
survey) are in :mod:`telecam.lab.questionnaires`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from telecam.errors import ConfigError, UnknownChoiceError

__all__ = ["FIELD_KINDS", "LIKERT_MAX", "LIKERT_MIN", "TEXT_MAX_CHARS", "Field", "Item", "Questionnaire"]

LIKERT_MIN = 1
LIKERT_MAX = 7
"""Every questionnaire item is answered with an integer in ``[LIKERT_MIN, LIKERT_MAX]``."""
FIELD_KINDS = ("int", "choice", "text")
"""The kinds of demographic fields."""
TEXT_MAX_CHARS = 200
"""The longest answer to a text field, characters."""
_KEY = re.compile(r"^[a-z][a-z0-9_]*$")


@dataclass(frozen=True)
class Item:
    """One seven-point item: ``key`` (unique in its questionnaire), the ``text`` shown, the
    ``scale`` it counts towards, ``reverse`` (scored ``8 - answer``), and the anchor labels
    ``low`` and ``high`` shown at 1 and 7."""

    key: str
    text: str
    scale: str
    reverse: bool = False
    low: str = ""
    high: str = ""

    def __post_init__(self) -> None:
        for name in ("key", "scale"):
            if not _KEY.match(getattr(self, name)):
                raise ConfigError(
                    f"questionnaire item {self.key!r}: {name} must be snake_case, got {getattr(self, name)!r}"
                )
        if not self.text.strip():
            raise ConfigError(f"questionnaire item {self.key!r}: empty text")


@dataclass(frozen=True)
class Questionnaire:
    """A ``key`` (``"tlx"``, ``"control"``), the ``title`` shown and its ``items`` in order; the
    ``instructions`` the participant reads (what the answers' scale means) and what its ``scored``
    scales mean (after reverse items are reversed: the report's figures say it)."""

    key: str
    title: str
    items: tuple[Item, ...]
    instructions: str = ""
    scored: str = ""

    def __post_init__(self) -> None:
        keys = [i.key for i in self.items]
        if not self.items or len(set(keys)) != len(keys):
            raise ConfigError(f"questionnaire {self.key!r}: items must be distinct and not empty, got {keys}")

    @property
    def scales(self) -> tuple[str, ...]:
        """The scales of the items, in the order they first appear."""
        return tuple(dict.fromkeys(i.scale for i in self.items))

    def items_of(self, scale: str) -> tuple[Item, ...]:
        """The items of ``scale``."""
        return tuple(i for i in self.items if i.scale == scale)


@dataclass(frozen=True)
class Field:
    """One question of the demographic survey: ``kind`` ``"int"`` (in ``[lo, hi]``), ``"choice"``
    (one of ``choices``) or ``"text"`` (at most 200 characters); ``required`` must be answered."""

    key: str
    text: str
    kind: str
    choices: tuple[str, ...] = ()
    lo: int | None = None
    hi: int | None = None
    required: bool = False

    def __post_init__(self) -> None:
        if self.kind not in FIELD_KINDS:
            raise UnknownChoiceError("demographic field kind", self.kind, FIELD_KINDS)
        if (self.kind == "choice") != bool(self.choices):
            raise ConfigError(f"demographic field {self.key!r}: choices are for (and needed by) kind 'choice'")
        if self.lo is not None and self.hi is not None and self.lo > self.hi:
            raise ConfigError(f"demographic field {self.key!r}: lo {self.lo} > hi {self.hi}")
