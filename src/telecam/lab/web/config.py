"""A study with people's settings (``telecam serve --study``'s flags), validated once, in one frozen dataclass.

The station's own settings (:class:`~telecam.station.config.StationConfig`) know nothing of the
study; :func:`check_station` says what a study asks of them (a fixed model: no online training).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from telecam.checks import check_int
from telecam.errors import ConfigError, UnknownChoiceError
from telecam.station.config import StationConfig

__all__ = ["StudyConfig", "check_station", "study_url"]


@dataclass(frozen=True)
class StudyConfig:
    """``design``: ``"study1"`` or ``"study2"`` (served at ``/study``); ``participant``: the ID the
    printed link opens (the page asks when ``None``); ``trials`` and ``conditions``: a shorter plan
    (see :func:`telecam.lab.plan.make_plan`); ``seed``: of the plans' counterbalancing and the
    design's layouts (``telecam serve --seed``, the one that also seeds the sessions). The flags
    of ``telecam serve --study`` are made from the fields' ``metadata`` (as :class:`StationConfig`'s).

    >>> StudyConfig("study2", conditions=["assist"]).conditions
    ('assist',)
    >>> StudyConfig("study3")
    Traceback (most recent call last):
    ...
    telecam.errors.UnknownChoiceError: unknown study design 'study3'; choose one of: study1, study2
    """

    design: str = field(
        metadata={
            "flag": "--study",
            "choices": ("study1", "study2"),
            "help": "run the paper's Study 1 or 2 with people at /study (the model stays fixed: no training)",
        }
    )
    participant: str | None = field(
        default=None, metadata={"help": "the participant the printed study link opens (e.g. P07)", "metavar": "ID"}
    )
    trials: int | None = field(
        default=None,
        metadata={
            "flag": "--study-trials",
            "help": "a shorter study: the first N trials per condition",
            "metavar": "N",
        },
    )
    conditions: tuple[str, ...] | None = field(
        default=None,
        metadata={
            "flag": "--study-conditions",
            "help": "a shorter study: only these conditions (camera modes)",
            "metavar": "A,B",
        },
    )
    seed: int = 0

    def __post_init__(self) -> None:
        from telecam.study.design import DESIGNS

        if self.design not in DESIGNS:
            raise UnknownChoiceError("study design", self.design, DESIGNS)
        if self.participant is not None and (not isinstance(self.participant, str) or not self.participant.strip()):
            raise ConfigError(f"station: participant must be an ID such as P07, got {self.participant!r}")
        if self.trials is not None:
            check_int("station: study_trials", self.trials, 1, 100)
        if self.conditions is not None:
            conditions = self.conditions
            if isinstance(conditions, str) or not all(isinstance(c, str) for c in conditions) or not conditions:
                raise ConfigError(f"station: study_conditions must be camera mode names, got {conditions!r}")
            object.__setattr__(self, "conditions", tuple(conditions))
        check_int("station: seed", self.seed, 0)


def check_station(station: StationConfig) -> None:
    """Refuse a station that cannot serve a study: one that trains online (a study serves a fixed
    model, as in the paper).

    >>> check_station(StationConfig())
    Traceback (most recent call last):
    ...
    telecam.errors.ConfigError: station: a study serves a fixed model (as in the paper); turn online training off
    """
    if station.train:
        raise ConfigError("station: a study serves a fixed model (as in the paper); turn online training off")


def study_url(station: StationConfig, study: StudyConfig, port: int | None = None) -> str:
    """The study page's address (with the participant and the token where there are any).

    >>> study_url(StationConfig(port=8000, train=False), StudyConfig("study1", participant="P07"))
    'http://127.0.0.1:8000/study?participant=P07'
    """
    query = [f"participant={study.participant}"] if study.participant else []
    query += [f"token={station.token}"] if station.token else []
    url = f"http://{station.url_host}:{station.port if port is None else port}/study"
    return f"{url}?{'&'.join(query)}" if query else url
