"""Tasks, their initial states and the generated scene."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from telecam.errors import ConfigError, UnknownChoiceError
from telecam.sim import TASKS, Placement, TaskSpec, random_spec, task_spec
from telecam.sim.constants import CUBE_SIZE, TABLE_TOP_Z
from telecam.sim.scene import build_mjcf, support_index
from telecam.sim.tasks import MIN_SEPARATION


@pytest.mark.parametrize("task", TASKS)
def test_fixed_spec_compiles_and_has_a_target_exactly_for_place_tasks(task: str) -> None:
    spec = task_spec(task)
    assert (spec.target is None) == (task == "pick")
    assert spec.kind == ("pick" if task == "pick" else "place")
    model = mujoco.MjModel.from_xml_string(build_mjcf(spec, 320, 180))
    assert (model.vis.global_.offwidth, model.vis.global_.offheight) == (320, 180)
    assert model.vis.quality.offsamples == 0 and model.vis.quality.shadowsize == 0
    # the red cube and each wooden cube is a free body; no weld holds anything
    assert model.nbody == 1 + 1 + len(spec.cubes) + 3 + (spec.target is not None and support_index(spec) is None)
    assert all(model.eq_type[i] == mujoco.mjtEq.mjEQ_JOINT for i in range(model.neq))


def test_place_configurations_are_as_in_fig5() -> None:
    top, side, top_side = (task_spec(t) for t in ("top-place", "side-place", "top-side-place"))
    assert top.target is not None and top.target.level == 1 and support_index(top) == 0
    assert side.target is not None and side.target.level == 0 and support_index(side) is None
    gap = np.hypot(side.target.x - side.cubes[0].x, side.target.y - side.cubes[0].y)
    assert gap == pytest.approx(CUBE_SIZE + 0.005)
    assert top_side.target is not None and top_side.target.level == 1
    assert [c.level for c in top_side.cubes] == [0, 0, 1]
    assert top_side.target.centre[2] == pytest.approx(TABLE_TOP_Z + 1.5 * CUBE_SIZE)


def test_random_layouts_are_seeded_separated_and_differ() -> None:
    a = random_spec("top-side-place", np.random.default_rng(7))
    assert a == random_spec("top-side-place", np.random.default_rng(7))
    others = {random_spec("top-side-place", np.random.default_rng(s)).red for s in range(20)}
    assert len(others) == 20
    for seed in range(50):
        spec = random_spec("side-place", np.random.default_rng(seed))
        assert spec.target is not None
        for p in (*spec.cubes, spec.target):
            assert np.hypot(p.x - spec.red.x, p.y - spec.red.y) >= MIN_SEPARATION


def test_bad_tasks_and_layouts_are_rejected() -> None:
    with pytest.raises(UnknownChoiceError, match="top-place"):
        task_spec("stack")
    with pytest.raises(ConfigError, match="off the table"):
        Placement(2.0, 0.0)
    with pytest.raises(ConfigError, match="place target"):
        TaskSpec("top-place", Placement(0.0, 0.0))
    with pytest.raises(ConfigError, match="size"):
        build_mjcf(task_spec("pick"), 8, 8)
