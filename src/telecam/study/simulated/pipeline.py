"""The paper's pipeline, closed in simulation: demonstrations, training, the study, the analysis.

1. the participants (seeded, :func:`~telecam.study.simulated.styles.draw_participants`) each fly
   ``demo_trials`` manual trials on random layouts; their attempts become telecam-sequence v1
   records (through the workplace's recorder, i.e. :func:`telecam.data.state.record_attempt`);
2. a viewpoint model (the default :class:`~telecam.model.config.ModelConfig`, 3 x 256) is
   trained on those records (:func:`telecam.training.layouts.fit`, the layout chosen on them), unless a model is given
   or no condition needs one;
3. every participant runs the design (:mod:`telecam.study.simulated.sessions`), the model fixed;
4. the trial table is analysed (:func:`telecam.study.analysis.analyze`), and with ``out`` the
   table, the records, the model, the figures and the report are written there.
"""

from __future__ import annotations

import os
import tempfile
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from telecam.data.jsonl import write_sequences
from telecam.data.record import ControlSequence
from telecam.errors import ConfigError
from telecam.model.api import Predictor
from telecam.sim.scene import check_rig
from telecam.study.analysis import analyze
from telecam.study.design import StudyDesign
from telecam.study.report import write_analysis
from telecam.study.simulated.perception import PerceptionModel
from telecam.study.simulated.runner import MAX_TRIAL_S
from telecam.study.simulated.sessions import STUDY_RIG, Job, PredictorSource, run_jobs
from telecam.study.simulated.styles import draw_participants
from telecam.training.config import TrainConfig

__all__ = [
    "POPULATION_KEY",
    "PipelineConfig",
    "StudyRun",
    "run_study",
    "train_on_records",
    "write_outputs",
]

POPULATION_KEY = 7
"""Seed key of the participant population (``default_rng([seed, POPULATION_KEY])``)."""
TRAIN_THREADS = 1
"""Torch threads while training: one. On this project's 2-core machine, shared with other jobs,
two threads trained 20x slower than one (threads spinning on contended cores)."""
MODEL_MODES = ("auto", "assist")
Progress = Callable[[str, int, int], None]


@dataclass(frozen=True)
class PipelineConfig:
    """What to run: the ``design``; ``demo_trials`` manual demonstration trials per participant;
    ``train`` a model on them (when a condition needs one and no ``model`` folder is given);
    ``epochs`` of training (:class:`~telecam.training.config.TrainConfig`'s default, 25 with the
    requests along the flights; before them it was 40, chosen on the participants'
    demonstrations, where 20 left the held-out error 2 degrees higher, see ``docs/study.md``);
    ``workers`` processes; ``max_trial_s``; ``out`` folder (or none);
    ``perception``, the participants' noise model (the calibrated default, ``docs/study.md``);
    ``rig``, the workplace the trials run on (:data:`telecam.sim.scene.RIGS`; by default
    :data:`~telecam.study.simulated.sessions.STUDY_RIG`, or ``ur``, the paper's two arms)."""

    design: StudyDesign
    demo_trials: int = 12
    train: bool = True
    model: Path | None = None
    epochs: int = TrainConfig.epochs
    workers: int = 1
    max_trial_s: float = MAX_TRIAL_S
    out: Path | None = None
    perception: PerceptionModel = field(default_factory=PerceptionModel)
    rig: str = STUDY_RIG

    def __post_init__(self) -> None:
        check_rig(self.rig)
        if not isinstance(self.perception, PerceptionModel):
            raise ConfigError(f"study: perception must be a PerceptionModel, got {type(self.perception).__name__}")
        for name, low in (("demo_trials", 1), ("epochs", 1), ("workers", 1)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < low:
                raise ConfigError(f"study: {name} must be an integer >= {low}, got {v!r}")
        if not 1.0 <= self.max_trial_s <= 3600.0:
            raise ConfigError(f"study: max_trial_s must be in [1, 3600] s, got {self.max_trial_s!r}")


@dataclass(frozen=True, eq=False)
class StudyRun:
    """The outcome: the JSON-ready ``result``, the study's trial ``rows``, the demonstrations'
    rows and records, and the files written."""

    result: dict[str, Any]
    rows: list[dict[str, Any]]
    demo_rows: list[dict[str, Any]] = field(default_factory=list)
    records: list[ControlSequence] = field(default_factory=list)
    files: list[Path] = field(default_factory=list)


def train_on_records(records: list[ControlSequence], out: Path, *, epochs: int, seed: int) -> dict[str, Any]:
    """Train the default model on ``records`` and save it as a checkpoint folder ``out``; facts."""
    from telecam.model.checkpoint import save_checkpoint
    from telecam.model.config import ModelConfig
    from telecam.training.layouts import fit

    if not records:
        raise ConfigError("study: the demonstrations gave no records to train on")
    import torch

    config = ModelConfig()
    threads = torch.get_num_threads()
    torch.set_num_threads(TRAIN_THREADS)
    try:
        tcfg = TrainConfig(epochs=epochs, seed=seed, progress=False)
        result, layout = fit(records, config, tcfg)
        network, config = result.network, layout.config
    finally:
        torch.set_num_threads(threads)
    info = {"source": "telecam study: the participants' manual demonstrations", "records": len(records)}
    save_checkpoint(out, network, config, info)
    return {**info, "epochs": epochs, "variant": config.variant, "layout": layout.name,
            "successes": int(sum(r.success for r in records))}  # fmt: skip


def run_study(
    config: PipelineConfig, *, predictor: Predictor | None = None, progress: Progress | None = None
) -> StudyRun:
    """Run the pipeline of the module docstring; ``predictor`` (a picklable
    :class:`~telecam.model.api.Predictor`) replaces the model folder and the training."""
    start, load = time.perf_counter(), _load()
    d = config.design
    participants = draw_participants(d.participants, np.random.default_rng([d.seed, POPULATION_KEY]))
    needs_model = any(m in MODEL_MODES for m in d.modes)
    source: PredictorSource = predictor if predictor is not None else config.model
    timing: dict[str, Any] = {}
    model_info: dict[str, Any] = {"source": "given" if source is not None else None}
    demo_rows: list[dict[str, Any]] = []
    records: list[ControlSequence] = []
    with tempfile.TemporaryDirectory(prefix="telecam-study-") as tmp:
        if needs_model and source is None:
            if not config.train:
                raise ConfigError("study: modes auto/assist need a model: pass --model DIR or --train-on-participants")
            t = time.perf_counter()
            jobs = [
                Job("demo", p, i, d, config.demo_trials, config.max_trial_s, config.perception, config.rig)
                for i, p in enumerate(participants)
            ]
            demos = run_jobs(jobs, workers=config.workers, progress=_stage(progress, "demonstrations"))
            demo_rows = [r for s in demos for r in s.rows]
            records = [r for s in demos for r in s.records]
            timing["demonstrations_s"] = round(time.perf_counter() - t, 2)
            t = time.perf_counter()
            folder = (config.out / "model") if config.out is not None else Path(tmp) / "model"
            model_info = train_on_records(records, folder, epochs=config.epochs, seed=d.seed)
            model_info["folder"] = str(folder) if config.out is not None else None
            timing["training_s"] = round(time.perf_counter() - t, 2)
            source = folder
        t = time.perf_counter()
        jobs = [
            Job("study", p, i, d, 0, config.max_trial_s, config.perception, config.rig)
            for i, p in enumerate(participants)
        ]
        sessions = run_jobs(jobs, workers=config.workers, predictor=source, progress=_stage(progress, "study"))
        rows = [r for s in sessions for r in s.rows]
        timing["study_s"] = round(time.perf_counter() - t, 2)
    result = analyze(rows, conditions=d.modes)
    timing.update(total_s=round(time.perf_counter() - start, 2), workers=config.workers, cpus=os.cpu_count(),
                  load_average_1min=[load, _load()], trials=len(rows), demonstration_trials=len(demo_rows))  # fmt: skip
    result.update(
        design={k: v for k, v in asdict(d).items() if k != "region"},
        seed=d.seed,
        rig=config.rig,
        model=model_info,
        timing=timing,
        perception={"renders": False, **asdict(config.perception)},
        styles={p.id: p.style.name for p in participants},
    )
    run = StudyRun(result, rows, demo_rows, records)
    if config.out is not None:
        run.files.extend(write_outputs(run, config.out))
    return run


def write_outputs(run: StudyRun, out: Path) -> list[Path]:
    """Write the trial table, the records, the result, the figures and the report into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    files = [out / "trials.csv"]
    pd.DataFrame(run.rows).to_csv(files[0], index=False)
    if run.records:
        files.append(out / "demonstrations.jsonl")
        write_sequences(files[-1], run.records)
    if run.demo_rows:
        files.append(out / "demonstration_trials.csv")
        pd.DataFrame(run.demo_rows).to_csv(files[-1], index=False)
    return files + write_analysis(run.result, run.rows, out)


def _stage(progress: Progress | None, name: str) -> Callable[[int, int], None] | None:
    if progress is None:
        return None
    return lambda done, total: progress(name, done, total)


def _load() -> float | None:
    return round(os.getloadavg()[0], 2) if hasattr(os, "getloadavg") else None
