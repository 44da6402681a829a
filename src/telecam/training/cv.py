"""k-fold cross-validation of the three variants (paper Table 1).

Each fold's model is trained on that fold's training sequences and the requests along their
flights (:mod:`telecam.training.augment`), with model selection on a held-out share of them
where the training settings ask for it (:mod:`telecam.training.selection`), after the input
layout was chosen on a held-out share of them (:mod:`telecam.training.layouts`); the test fold,
its recorded requests alone, never takes part in training or in either choice.

The layout is the operator's (whether they choose views fixed in the world), not a row's, so it
is chosen once per fold, by :data:`CHOOSER` (the product's model), and every row that has a choice
(all but ``paper``) trains in it: one choice per fold instead of one per row and fold.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np
import torch
from tqdm import tqdm

from telecam.data.record import ControlSequence
from telecam.errors import ConfigError, UnknownChoiceError
from telecam.model.config import VARIANTS, ModelConfig
from telecam.training.config import ROWS, TrainConfig
from telecam.training.dataset import TrainingSet
from telecam.training.evaluate import evaluate_network, summarize
from telecam.training.layouts import choose_layout, layout_name, layout_options
from telecam.training.loop import EpochRecord, train_model

__all__ = ["CHOOSER", "ROWS", "cross_validate", "fold_indices", "row_config", "rows_with_choice"]

CHOOSER = "contrastive-2s"
"""The row whose model chooses each fold's layout for every row (:mod:`telecam.training.layouts`)."""


def fold_indices(n: int, folds: int, seed: int) -> list[np.ndarray]:
    """A seeded split of ``range(n)`` into ``folds`` near-equal test folds.

    >>> [len(f) for f in fold_indices(10, 3, 0)]
    [4, 3, 3]
    """
    if folds < 2 or folds > n:
        raise ConfigError(f"need 2 <= folds <= number of sequences ({n}), got {folds}")
    return [np.sort(f) for f in np.array_split(np.random.default_rng(seed).permutation(n), folds)]


def row_config(base: ModelConfig, row: str) -> ModelConfig:
    """The model config of one of :data:`ROWS` on top of ``base``.

    >>> row_config(ModelConfig(), "paper").features
    'paper'
    """
    if row not in ROWS:
        raise UnknownChoiceError("cv row", row, ROWS)
    if row == "paper":
        return replace(base, variant="contrastive-2s", features="paper", ablate=())
    return replace(base, variant=row)


def rows_with_choice(configs: dict[str, ModelConfig], tcfg: TrainConfig) -> list[str]:
    """The rows of ``configs`` (row name -> model config) whose layout each fold chooses: those with
    more than one :func:`~telecam.training.layouts.layout_options`; none without ``tcfg.choose_layout``.

    >>> rows_with_choice({r: row_config(ModelConfig(), r) for r in ("regression", "paper")}, TrainConfig())
    ['regression']
    """
    return [r for r, c in configs.items() if tcfg.choose_layout and len(layout_options(c)) > 1]


class _Folds:
    """The inputs of every row and the folds, built once (in each worker process too)."""

    def __init__(
        self, sequences: Sequence[ControlSequence], configs: dict[str, ModelConfig], splits: list[np.ndarray],
        tcfg: TrainConfig,
    ):  # fmt: skip
        self.configs = configs
        choosing = rows_with_choice(configs, tcfg)
        # the model that chooses every fold's layout (None: no row has a choice)
        self.chooser = replace(configs[choosing[0]], variant=CHOOSER) if choosing else None
        self.built: dict[tuple[str, tuple[str, ...]], TrainingSet] = {}  # the inputs do not depend on the variant
        for cfg in configs.values():
            for option in self._options(cfg, tcfg):
                key = (option.features, option.ablate)
                if key not in self.built:
                    self.built[key] = TrainingSet.build(sequences, option, along=tcfg.along)
        self.n = len(sequences)
        self.splits = splits

    @staticmethod
    def _options(cfg: ModelConfig, tcfg: TrainConfig) -> tuple[ModelConfig, ...]:
        return layout_options(cfg) if tcfg.choose_layout else (cfg,)

    def _train_origins(self, k: int) -> np.ndarray:
        return np.setdiff1d(np.arange(self.n), self.splits[k])

    def choose(self, k: int, tcfg: TrainConfig) -> str:
        """Fold ``k``'s layout, chosen by :data:`CHOOSER` on the fold's training part alone (``""``: no choice)."""
        if self.chooser is None:
            return ""
        tcfg = replace(tcfg, seed=tcfg.seed + k)
        sets = [(c, self.built[(c.features, c.ablate)]) for c in self._options(self.chooser, tcfg)]
        return choose_layout(sets, self._train_origins(k), tcfg)[0].name

    def run(self, k: int, row: str, tcfg: TrainConfig, layout: str) -> _FoldResult:
        """Fold ``k``'s test errors (degrees), the epoch kept, the training curve and the layout, for
        ``row`` trained in ``layout`` (:func:`~telecam.training.layouts.layout_name`) where it has the choice."""
        tcfg = replace(tcfg, seed=tcfg.seed + k)
        options = self._options(self.configs[row], tcfg)
        cfg = next((c for c in options if layout_name(c) == layout), options[0])
        data = self.built[(cfg.features, cfg.ablate)]
        result = train_model(data.from_origins(self._train_origins(k)), cfg, tcfg)  # the requests along too
        test = data.from_origins(self.splits[k], derived=False)
        errors = evaluate_network(result.network, cfg, test, result.precision)
        return errors, result.best_epoch, result.curve, layout_name(cfg)


_FoldResult = tuple[np.ndarray, int, list[EpochRecord], str]
_WORKER: tuple[_Folds, TrainConfig] | None = None


def _start_worker(sequences: list[ControlSequence], configs: dict[str, ModelConfig], splits: list[np.ndarray],
                  tcfg: TrainConfig, threads: int) -> None:  # fmt: skip
    global _WORKER
    torch.set_num_threads(threads)
    _WORKER = (_Folds(sequences, configs, splits, tcfg), tcfg)


def _worker() -> tuple[_Folds, TrainConfig]:
    if _WORKER is None:  # pragma: no cover - the pool's initializer always ran
        raise RuntimeError("cv worker used before it was started")
    return _WORKER


def _choose(k: int) -> str:
    plan, tcfg = _worker()
    return plan.choose(k, tcfg)


def _work(job: tuple[int, str, str]) -> _FoldResult:
    plan, tcfg = _worker()
    return plan.run(*job[:2], tcfg, job[2])


def cross_validate(
    sequences: Sequence[ControlSequence],
    *,
    folds: int = 5,
    seed: int = 0,
    variants: Sequence[str] = VARIANTS,
    model_config: ModelConfig | None = None,
    train_config: TrainConfig | None = None,
    progress: bool = False,
    jobs: int = 1,
    curves: dict[str, list[list[EpochRecord]]] | None = None,
) -> dict[str, dict[str, float | int]]:
    """Per row of ``variants`` (:data:`ROWS`), the summary of the test errors pooled over the folds
    (:func:`~telecam.training.evaluate.summarize`), with ``best_epoch_mean``: the mean epoch
    that model selection kept, and ``world_folds``: in how many folds the layout chosen on the
    fold's training part (:mod:`telecam.training.layouts`) put the world features in.

    ``jobs`` > 1 trains that many models at once in worker processes, each with an equal share
    of this process's torch threads (on a 2-core CPU two one-thread trainings do more than one
    two-thread training). Each model is seeded by its fold alone, so ``jobs`` changes only the
    summation order inside the matmuls (float32 round-off). ``curves``, when given, is filled
    with each row's training curve per fold, in fold order
    (:func:`telecam.training.plots.write_cv_curves` draws them).
    """
    if jobs < 1:
        raise ConfigError(f"cv: jobs must be >= 1, got {jobs}")
    base = model_config or ModelConfig()
    tcfg = train_config or TrainConfig(seed=seed)
    configs = {v: row_config(base, v) for v in variants}
    splits = fold_indices(len(sequences), folds, seed)
    choosing = bool(rows_with_choice(configs, tcfg))
    chosen = [""] * folds
    jobs_list = [(k, v) for k in range(folds) for v in variants]
    bar = tqdm(total=len(jobs_list) + (folds if choosing else 0), desc="cv", unit="model",
               disable=(not progress) or None, leave=False)  # fmt: skip
    results: list[_FoldResult] = []
    if jobs == 1:
        plan = _Folds(sequences, configs, splits, tcfg)
        for k in range(folds) if choosing else ():
            chosen[k] = plan.choose(k, tcfg)
            bar.update()
        for k, v in jobs_list:
            results.append(plan.run(k, v, tcfg, chosen[k]))
            bar.update()
    else:
        import multiprocessing

        threads = max(1, torch.get_num_threads() // jobs)
        init = (list(sequences), configs, splits, tcfg, threads)
        ctx = multiprocessing.get_context("spawn")
        with ctx.Pool(min(jobs, len(jobs_list)), initializer=_start_worker, initargs=init) as pool:
            for k, name in enumerate(pool.imap(_choose, range(folds) if choosing else ())):
                chosen[k] = name
                bar.update()
            for r in pool.imap(_work, [(k, v, chosen[k]) for k, v in jobs_list]):
                results.append(r)
                bar.update()
            pool.close()  # let the workers exit on their own (terminate() leaks their semaphores)
            pool.join()
    bar.close()
    errors: dict[str, list[np.ndarray]] = {v: [] for v in variants}
    epochs: dict[str, list[int]] = {v: [] for v in variants}
    world: dict[str, list[bool]] = {v: [] for v in variants}
    for (_, v), (err, epoch, curve, layout) in zip(jobs_list, results, strict=True):
        errors[v].append(err)
        epochs[v].append(epoch)
        world[v].append(layout == "world")
        if curves is not None:
            curves.setdefault(v, []).append(curve)
    return {
        v: {**summarize(np.concatenate(errors[v])), "best_epoch_mean": float(np.mean(epochs[v])),
            "world_folds": int(sum(world[v]))}
        for v in variants
    }  # fmt: skip
