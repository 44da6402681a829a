import numpy as np
import pytest
import torch

from telecam.geometry import spherical_to_directions
from telecam.training.labels import SEEN_WEIGHT, UNSEEN_WEIGHT, contrastive_labels
from telecam.training.loss import contrastive_loss, sample_candidates


def _dirs(pairs_deg):
    a = np.radians(np.asarray(pairs_deg, dtype=float))
    return spherical_to_directions(a[:, 0], a[:, 1])


# Trajectory in the fixture: (60, 0) -> (55, 20) -> (50, 40) deg, about the target.
CANDIDATES = _dirs(
    [
        [50, 40],  # 0: at tau_K -> positive
        [52, 45],  # 1: within 10 deg of tau_K -> positive
        [60, 0],  # 2: the start, seen, > 10 deg from tau_K -> seen negative
        [57.5, 10],  # 3: between the first two samples: on the path, not near a sample -> seen negative
        [75, 0],  # 4: 15 deg off the start -> unseen
        [40, -40],  # 5: far -> unseen
    ]
)


def test_success_labels_follow_eq2(make_sequence) -> None:
    seq = make_sequence()
    lab = contrastive_labels(seq, CANDIDATES)
    assert lab.target.tolist() == [1, 1, 0, 0, 0, 0]
    assert lab.weight.tolist() == pytest.approx([SEEN_WEIGHT] * 4 + [UNSEEN_WEIGHT] * 2)
    assert lab.seen.tolist() == [True, True, True, True, False, False]


def test_failure_labels_follow_eq3(make_sequence) -> None:
    lab = contrastive_labels(make_sequence(success=False), CANDIDATES)
    assert lab.target.tolist() == [0] * 6
    assert lab.weight.tolist() == pytest.approx([SEEN_WEIGHT] * 4 + [UNSEEN_WEIGHT] * 2)


def test_path_distance_is_to_the_arc(make_sequence) -> None:
    # Candidate 3 is > 5 deg from both neighbouring samples but on the arc between them.
    seq = make_sequence()
    from telecam.geometry import angle_between

    to_samples = np.degrees(angle_between(CANDIDATES[3], seq.camera_offsets)).min()
    assert to_samples > 5.0
    assert contrastive_labels(seq, CANDIDATES, d_t_deg=4.0).seen[3]


def test_loss_weights_match_eq5() -> None:
    logits = torch.tensor([[0.0, 2.0, -1.0]])
    target = torch.tensor([[1.0, 0.0, 0.0]])
    weight = torch.tensor([[0.7, 0.7, 0.3]])
    bce = torch.nn.functional.binary_cross_entropy_with_logits(logits, target, reduction="none")
    expected = float((weight * bce).sum() / 3)
    assert float(contrastive_loss(logits, target, weight, torch.ones(1, 3), 3)) == pytest.approx(expected)


def test_candidate_sampling_is_unbiased() -> None:
    seen = torch.zeros(1, 50, dtype=torch.bool)
    seen[0, :5] = True
    values = torch.arange(50, dtype=torch.float32)[None]
    gen = torch.Generator().manual_seed(0)
    estimates = []
    for _ in range(3000):
        idx, prob = sample_candidates(seen, 12, gen)
        assert seen.gather(1, idx)[0, :5].all()  # the seen ones always come first
        estimates.append(float((values.gather(1, idx) / prob).sum()))
    assert np.mean(estimates) == pytest.approx(float(values.sum()), rel=0.02)


@pytest.mark.parametrize("n_seen", [0, 5, 40, 64, 100, 120])
def test_sampling_is_stratified_and_unbiased_however_many_are_seen(n_seen: int) -> None:
    """More seen candidates than samples (up to 121 in the simulated operators' data): the unseen
    ones still get their share, and the weighted sum still estimates the full one."""
    from telecam.training.loss import UNSEEN_SHARE

    n, m = 128, 64
    seen = torch.zeros(2, n, dtype=torch.bool)
    seen[0, :n_seen] = True
    seen[1, n - n_seen :] = True
    values = torch.rand(2, n, generator=torch.Generator().manual_seed(1))
    gen = torch.Generator().manual_seed(0)
    est = []
    for _ in range(2000):
        idx, prob = sample_candidates(seen, m, gen)
        picked = seen.gather(1, idx)
        assert all(len(set(row.tolist())) == m for row in idx)
        unseen = (~picked).sum(1)
        assert torch.all(unseen >= min(n - n_seen, int(np.ceil(UNSEEN_SHARE * m))))
        assert torch.all(picked.sum(1) == min(n_seen, m - unseen[0]))
        est.append((values.gather(1, idx) / prob).sum(1))
    mean = torch.stack(est).mean(0)
    assert mean.numpy() == pytest.approx(values.sum(1).numpy(), rel=0.02)


def test_sampling_takes_all_when_few_candidates() -> None:
    idx, prob = sample_candidates(torch.zeros(2, 4, dtype=torch.bool), 10, torch.Generator())
    assert idx.shape == (2, 4) and torch.all(prob == 1)


def test_warm_start_begins_from_the_given_weights(make_sequence) -> None:
    from telecam.model.config import ModelConfig
    from telecam.training.config import TrainConfig
    from telecam.training.dataset import TrainingSet
    from telecam.training.loop import train_network

    cfg = ModelConfig(hidden=(16, 16))
    data = TrainingSet.build([make_sequence(id=f"s{i}") for i in range(4)], cfg, along=0)
    first = train_network(data, cfg, TrainConfig(epochs=1, progress=False, seed=0))
    again = train_network(
        data, cfg, TrainConfig(epochs=1, lr=1e-12, lr_final=1e-12, progress=False, seed=5), init=first
    )
    for a, b in zip(first.parameters(), again.parameters(), strict=True):
        assert torch.allclose(a, b, atol=1e-6)


def test_training_is_deterministic_given_a_seed(make_sequence) -> None:
    from telecam.model.config import ModelConfig
    from telecam.training.config import TrainConfig
    from telecam.training.dataset import TrainingSet
    from telecam.training.loop import train_network

    cfg = ModelConfig(hidden=(32, 32))
    data = TrainingSet.build([make_sequence(id=f"s{i}", success=i % 3 > 0) for i in range(6)], cfg, along=0)
    runs = [train_network(data, cfg, TrainConfig(epochs=2, batch_size=4, progress=False, seed=s)) for s in (7, 7, 8)]
    same = [all(torch.equal(a, b) for a, b in zip(runs[0].parameters(), r.parameters(), strict=True)) for r in runs]
    assert same == [True, True, False]


def test_every_candidate_of_a_stratum_is_drawn_equally_often() -> None:
    """Uniform within each stratum: each seen (unseen) candidate is picked with its stratum's
    inclusion probability, wherever it sits in the row."""
    n, m, rounds = 60, 16, 4000
    seen = torch.zeros(1, n, dtype=torch.bool)
    seen[0, ::3] = True  # 20 seen, spread over the row
    gen = torch.Generator().manual_seed(3)
    counts = torch.zeros(n)
    for _ in range(rounds):
        idx, prob = sample_candidates(seen, m, gen)
        counts[idx[0]] += 1
    p = {bool(s): float(pr) for s, pr in zip(seen.gather(1, idx)[0], prob[0], strict=True)}
    expected = torch.where(seen[0], p[True], p[False]) * rounds
    assert torch.all((counts - expected).abs() < 4 * expected.sqrt())
