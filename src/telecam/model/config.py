"""The model's configuration: variant, sizes, candidate set, history sampling."""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from typing import Any

from telecam.errors import ConfigError, UnknownChoiceError
from telecam.geometry.region import DEFAULT_REGION, FeasibleRegion
from telecam.model.features import DEFAULT_ABLATE

__all__ = ["VARIANTS", "ModelConfig"]

VARIANTS = ("contrastive-2s", "contrastive-0s", "regression")
"""Table 1's three variants: the model, the model without motion history, direct regression."""


@dataclass(frozen=True)
class ModelConfig:
    """Everything needed to rebuild a model and its inputs (saved beside the weights).

    ``hidden``: widths of F's hidden layers (paper: 3 x 512; telecam: 3 x 256, as accurate with the
    requests along the flights and half the cost, docs/model.md). ``motion_hidden``: E's one
    hidden layer (paper: 256); ``motion_dim``: E's output width. ``history_s``: seconds of
    gripper motion E sees, resampled to ``history_steps`` poses. ``n_sphere``: Fibonacci
    points on the whole sphere, of which those in ``region`` are the candidates. ``features``:
    the input layout (:data:`telecam.model.features.LAYOUTS`: telecam's, or exactly the paper's);
    ``ablate``: engineered features left out (:data:`telecam.model.features.ABLATIONS`; by
    default :data:`telecam.model.features.DEFAULT_ABLATE`, ignored for the paper's layout).
    """

    variant: str = "contrastive-2s"
    hidden: tuple[int, ...] = (256, 256, 256)
    motion_hidden: int = 256
    motion_dim: int = 64
    history_s: float = 2.0
    history_steps: int = 20
    n_sphere: int = 2000
    region: FeasibleRegion = field(default_factory=lambda: DEFAULT_REGION)
    features: str = "telecam"
    ablate: tuple[str, ...] = DEFAULT_ABLATE

    def __post_init__(self) -> None:
        if self.variant not in VARIANTS:
            raise UnknownChoiceError("variant", self.variant, VARIANTS)
        object.__setattr__(self, "hidden", tuple(int(h) for h in self.hidden))
        if not self.hidden or min(self.hidden) < 1:
            raise ConfigError(f"hidden widths must be >= 1, got {self.hidden}")
        if self.motion_hidden < 1 or self.motion_dim < 1:
            raise ConfigError(f"motion sizes must be >= 1, got {self.motion_hidden}, {self.motion_dim}")
        if not self.history_s > 0 or self.history_steps < 1:
            raise ConfigError(f"history must be > 0 s in >= 1 steps, got {self.history_s} s, {self.history_steps}")
        if self.n_sphere < 10:
            raise ConfigError(f"n_sphere must be >= 10, got {self.n_sphere}")
        from telecam.model.features import check_inputs

        ablate = tuple(sorted(set(self.ablate)))
        object.__setattr__(self, "ablate", () if self.features == "paper" and ablate == DEFAULT_ABLATE else ablate)
        check_inputs(self.features, self.ablate)

    @property
    def uses_motion(self) -> bool:
        return self.variant != "contrastive-0s"

    @property
    def contrastive(self) -> bool:
        return self.variant != "regression"

    def to_json(self) -> dict[str, Any]:
        d = asdict(self)
        d["hidden"] = list(self.hidden)
        d["ablate"] = list(self.ablate)
        return d

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> ModelConfig:
        d = dict(d)
        region = d.pop("region", None)
        known = set(cls.__dataclass_fields__)
        unknown = sorted(set(d) - known)
        if unknown:
            raise ConfigError(f"unknown model config field {unknown[0]!r}; valid: {', '.join(sorted(known))}")
        return cls(region=FeasibleRegion(**region) if region else DEFAULT_REGION, **d)

    def dumps(self) -> str:
        return json.dumps(self.to_json(), indent=2)
