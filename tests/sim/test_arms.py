"""The two-arm rig: the UR kinematics, their MJCF, the scene, the IK and the reachable views."""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import replace
from typing import cast

import gymnasium
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import telecam  # noqa: F401 (registers telecam/PickPlace-v0)
from telecam.cli import main
from telecam.errors import ConfigError, UnknownChoiceError
from telecam.geometry.candidates import CandidateSet
from telecam.geometry.spherical import Viewpoint, spherical_to_directions
from telecam.sim import Workplace
from telecam.sim.arms.bench import time_ik
from telecam.sim.arms.handles import ArmHandles
from telecam.sim.arms.ik import DualArmIK
from telecam.sim.arms.layout import CAMERA_ARM, CONTROL_DT, GRIPPER_ARM
from telecam.sim.arms.model import ArmsModel, camera_pose, tcp_pose
from telecam.sim.arms.reach import ArmReach, ReachableViews, any_feasible, feasible_solutions, start_postures
from telecam.sim.arms.rig import URRig
from telecam.sim.arms.ur import UR10E, UR16E, flange_pose, inverse_kinematics
from telecam.sim.env import PickPlaceEnv
from telecam.sim.render import FrameRenderer
from telecam.sim.scene import RIGS, build_mjcf
from telecam.sim.scripted import pick_and_place
from telecam.sim.tasks import TASKS, task_spec

ARMS = ((UR16E, GRIPPER_ARM), (UR10E, CAMERA_ARM))


def _flange(model: mujoco.MjModel, data: mujoco.MjData, prefix: str) -> np.ndarray:
    b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"{prefix}_flange")
    t = np.eye(4)
    t[:3, :3] = data.xmat[b].reshape(3, 3)
    t[:3, 3] = data.xpos[b]
    return t


def test_published_figures() -> None:
    assert UR10E.a[1:3] == (-0.6127, -0.57155) and UR16E.a[1:3] == (-0.4784, -0.36)
    for arm in (UR10E, UR16E):
        assert arm.d == (0.1807, 0.0, 0.0, 0.17415, 0.11985, 0.11655)
        assert np.allclose(np.degrees(arm.max_speed), [120, 120, 180, 180, 180, 180])
        assert np.allclose(np.degrees(arm.upper), [360, 360, 180, 360, 360, 360])
    with pytest.raises(ConfigError, match="6 finite"):
        replace(UR10E, d=(0.1, 0.2))
    with pytest.raises(ConfigError, match="not a UR geometry"):
        replace(UR10E, a=(0.1, -0.6, -0.5, 0.0, 0.0, 0.0))


@pytest.mark.parametrize("rig_scene", [False, True])
def test_mjcf_forward_kinematics_is_the_dh_chain(rig_scene: bool) -> None:
    """The MJCF's flange frames equal the DH parameters' (both arms, random joint angles)."""
    if rig_scene:
        model = mujoco.MjModel.from_xml_string(build_mjcf(task_spec("pick"), 160, 90, rig="ur"))
    else:
        model = ArmsModel().model
    data = mujoco.MjData(model)
    rng = np.random.default_rng(0)
    for arm, mount in ARMS:
        adr = [model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j)] for j in mount.joints]
        for _ in range(20):
            q = rng.uniform(-np.pi, np.pi, 6)
            data.qpos[adr] = q
            mujoco.mj_kinematics(model, data)
            expected = mount.to_world() @ flange_pose(arm, q)
            assert np.allclose(_flange(model, data, mount.prefix), expected, atol=1e-9)


def test_closed_form_ik_inverts_the_forward_kinematics() -> None:
    rng = np.random.default_rng(1)
    for arm, _ in ARMS:
        for _ in range(200):
            q = rng.uniform(-np.pi, np.pi, 6)
            pose = flange_pose(arm, q)
            sols = inverse_kinematics(arm, pose)
            found = sols[np.isfinite(sols[:, 0])]
            assert len(found) >= 2
            assert all(np.allclose(flange_pose(arm, s), pose, atol=1e-7) for s in found)
            assert np.any(np.all(np.isclose(np.angle(np.exp(1j * (found - q))), 0.0, atol=1e-6), axis=1))
    far = np.eye(4)
    far[:3, 3] = [3.0, 0.0, 0.0]
    assert np.isnan(inverse_kinematics(UR10E, far)).all()


def test_floating_rig_stays_the_default_and_unknown_rigs_list_the_choices() -> None:
    spec = task_spec("top-place")
    assert RIGS == ("floating", "ur")
    assert build_mjcf(spec) == build_mjcf(spec, rig="floating")
    assert "ur16e" not in build_mjcf(spec) and "gripper_x" not in build_mjcf(spec, rig="ur")
    with pytest.raises(UnknownChoiceError, match="choose one of: floating, ur"):
        build_mjcf(spec, rig="panda")


@pytest.fixture(scope="module")
def homes() -> tuple[np.ndarray, np.ndarray]:
    spec = task_spec("top-place")
    return start_postures(ArmsModel(), spec.gripper, spec.view, spec.red.centre)


@pytest.mark.parametrize("task", TASKS)
def test_ur_scene_smoke_holds_still_and_renders_both_arms(task: str, homes: tuple[np.ndarray, np.ndarray]) -> None:
    spec = task_spec(task)
    model = mujoco.MjModel.from_xml_string(build_mjcf(spec, 320, 180, rig="ur"))
    data = mujoco.MjData(model)
    arms = ArmHandles(model)
    qg, qc = homes
    arms.place(data, qg, qc)
    for _ in range(250):
        mujoco.mj_step(model, data)
    assert np.abs(arms.q(data, "gripper") - qg).max() < 1e-3 and np.abs(arms.q(data, "camera") - qc).max() < 1e-3
    tcp = data.site_xpos[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "tcp")]
    assert np.allclose(tcp, spec.gripper[:3], atol=2e-3)
    renderer = FrameRenderer(model)
    try:
        cam = mujoco.MjvCamera()
        arms.use_arm_camera(cam)
        frame = renderer.render(data, cam, 320, 180)
        assert frame.shape == (180, 320, 3) and frame.std() > 5
        seen = {model.geom(int(g)).name for g in np.unique(renderer.segment(data, cam, 320, 180)) if g >= 0}
        assert "red_cube" in seen and {"finger_left", "finger_right"} & seen  # the operator's view
        overview = mujoco.MjvCamera()
        overview.lookat[:], overview.distance, overview.azimuth, overview.elevation = [0, 0, 0.9], 3.0, -120, -30
        seen = {model.geom(int(g)).name for g in np.unique(renderer.segment(data, overview, 320, 180)) if g >= 0}
        assert any(n.startswith("ur16e_") for n in seen) and any(n.startswith("ur10e_") for n in seen)
    finally:
        renderer.close()


def test_arm_camera_has_the_realsense_field_of_view() -> None:
    model = mujoco.MjModel.from_xml_string(build_mjcf(task_spec("pick"), 1280, 720, rig="ur"))
    cam = ArmHandles(model).camera_id
    assert model.cam_fovy[cam] == pytest.approx(42.0) and tuple(model.cam_resolution[cam]) == (1280, 720)


def test_ik_tracks_within_the_speed_limits_and_keeps_the_arms_apart(homes: tuple[np.ndarray, np.ndarray]) -> None:
    model = ArmsModel()
    ik = DualArmIK(model)
    qg, qc = homes
    ik.reset(qg, qc)
    speeds = np.array(UR16E.max_speed)
    goal = tcp_pose([0.0, -0.1, 0.85], 0.5)
    centre = task_spec("top-place").red.centre
    ik.set_targets(goal, camera_pose(Viewpoint.from_degrees(40.0, 60.0), centre))
    prev = (qg, qc)
    for _ in range(300):
        step = ik.step()
        for q, p in zip((step.gripper, step.camera), prev, strict=True):
            assert np.all(np.abs(q - p) <= speeds * CONTROL_DT * (1 + 1e-6))
        prev = (step.gripper, step.camera)
    assert step.gripper_error < 1e-3 and step.camera_error < 1e-3
    # the camera sent into the gripper arm's wrist: the IK stops short, nothing ever touches
    model.set(gripper=step.gripper, camera=step.camera)
    wrist = model.data.xpos[mujoco.mj_name2id(model.model, mujoco.mjtObj.mjOBJ_BODY, "ur16e_link5")]
    into = camera_pose(Viewpoint.from_degrees(60.0, 20.0, 0.6), wrist)
    into[:3, 3] = wrist
    ik.set_targets(camera=into)
    for _ in range(300):
        step = ik.step()
        model.set(gripper=step.gripper, camera=step.camera)
        assert not model.in_collision(), model.contacts()
    assert step.camera_error > 0.04 and step.gripper_error < 0.005, step  # the camera gives way
    with pytest.raises(ConfigError, match="finite"):
        ik.set_targets(tcp=np.full((4, 4), np.nan))
    with pytest.raises(UnknownChoiceError, match="choose one of: daqp"):
        DualArmIK(model, solver="cplex")


def test_an_ik_program_without_a_solution_is_relaxed_not_raised(homes: tuple[np.ndarray, np.ndarray]) -> None:
    """A joint just outside its range asks for a return faster than its speed limit: no solution
    with every limit. The tick puts it back in range and goes on (counted), it does not raise."""
    ik = DualArmIK(ArmsModel())
    qg, qc = homes
    ik.reset(qg, qc)
    m = ik.arms.model
    q = ik.configuration.q.copy()
    j = int(ik.arms.qpos_index["camera"][2])  # the elbow, +-180 deg
    q[j] = m.jnt_range[j, 1] + 0.05
    ik.configuration.update(q)
    step = ik.step()
    assert ik.relaxed == 1 and np.all(np.abs(step.camera) <= m.jnt_range[ik.arms.qpos_index["camera"], 1] + 1e-9)
    ik.step()
    assert ik.relaxed == 1  # back in range: the full program again


def test_a_camera_placed_at_once_keeps_every_joint_in_its_range(make_workplace: Callable[..., Workplace]) -> None:
    """The jump to the closed-form solution nearest the arm's joints never unwraps a joint out of its
    range (it did, and the next IK tick had no solution: issue 15's Study 1 on the arms)."""
    wp = make_workplace("top-place", rig="ur")
    rig = wp.rig
    assert isinstance(rig, URRig)
    arm, _ = rig.solver.arm("camera")
    rng = np.random.default_rng(0)
    for _ in range(40):
        theta, phi = wp.region.sample(rng)
        wp.set_camera(Viewpoint(float(theta), float(phi)))
        q = rig.arms.q(rig.data, "camera")
        assert np.all(q >= np.array(arm.lower) - 1e-9) and np.all(q <= np.array(arm.upper) + 1e-9)
    wp.wait(0.5)
    assert rig.ik.relaxed == 0


def test_reachable_views_are_cached_per_position(homes: tuple[np.ndarray, np.ndarray]) -> None:
    theta = np.radians([55.0, 80.0])
    phi = np.radians([20.0, 180.0])
    views = ReachableViews(spherical_to_directions(theta, phi), gripper_q=homes[0])
    centre = task_spec("top-place").red.centre
    mask = views.mask(centre)
    assert mask.tolist() == [True, False]  # the start view; behind the gripper arm, 1.4 m from the camera arm
    assert views.table(centre + 1e-5) is views.table(centre)  # the same millimetre, the same answer
    model = views.model
    pose = camera_pose(Viewpoint.from_degrees(55.0, 20.0), centre)
    for q in feasible_solutions(model, "camera", pose):
        model.set(camera=q)
        assert not model.in_collision()
        cam = model.site_pose(model.camera_site)
        assert np.allclose(cam, pose, atol=1e-6)
    with pytest.raises(ConfigError, match="shape"):
        ReachableViews(np.zeros((3, 2)))


def test_ik_benchmark_and_command(capsys: pytest.CaptureFixture[str]) -> None:
    median, p90 = time_ik(ticks=20, repeats=1)
    assert 0 < median <= p90
    argv = ["arms-bench", "--ticks", "10", "--repeats", "1", "--no-reach", "--no-trials", "--no-occlusion", "--json"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["ik_ms_median"] > 0 and out["reach"] == [] and out["trials"] == [] and out["occlusion"] == []


def test_candidate_masks_and_the_single_view_test(homes: tuple[np.ndarray, np.ndarray]) -> None:
    candidates = CandidateSet()
    views = ReachableViews.for_candidates(candidates, radii=(0.6,), gripper_q=homes[0])
    centre = task_spec("side-place").red.centre
    mask = views.mask(centre)
    assert mask.shape == (len(candidates),) and mask.mean() > 0.9
    assert views.reachable(Viewpoint.from_degrees(55.0, 20.0), centre)
    assert not views.reachable(Viewpoint.from_degrees(80.0, 180.0, 0.7), centre)
    path = [Viewpoint.from_degrees(80.0, phi, 0.7) for phi in (20.0, 90.0, 135.0, 180.0)]
    k = views.reachable_prefix(path, centre)
    assert 1 <= k < len(path) and all(views.reachable(v, centre) for v in path[:k])
    live = ArmReach(lambda: homes[0])  # the live reach answers as the cached one, the gripper arm at home
    sample = [
        Viewpoint(float(t), float(p), 0.6) for t, p in zip(candidates.theta[::9], candidates.phi[::9], strict=True)
    ]
    far = [Viewpoint.from_degrees(80.0, phi, 0.7) for phi in (90.0, 135.0, 180.0)]
    assert [live.reachable(v, centre) for v in sample + far] == [views.reachable(v, centre) for v in sample + far]
    model = ArmsModel()
    model.set(gripper=homes[0])
    for v in sample[:5] + far:
        pose = camera_pose(v, centre)
        assert any_feasible(model, "camera", pose) == (len(feasible_solutions(model, "camera", pose)) > 0)


@pytest.mark.parametrize("task", TASKS)
def test_scripted_pick_and_place_through_the_arms(task: str, make_workplace: Callable[..., Workplace]) -> None:
    wp = make_workplace(task, rig="ur")
    result = pick_and_place(wp)
    assert result.done and result.success
    assert wp.render().shape == (90, 160, 3)


def test_ur_workplace_flies_the_camera_arm_and_keeps_the_floating_default(
    make_workplace: Callable[..., Workplace],
) -> None:
    assert make_workplace("pick").rig.rig == "floating"
    wp = make_workplace("pick", rig="ur")
    rig = wp.rig
    assert isinstance(rig, URRig)
    start = rig.camera_position()
    assert np.allclose(start, wp.camera_position, atol=1e-3)  # placed at once: the arm is there
    view = Viewpoint.from_degrees(40.0, 70.0)
    wp.set_camera(view, dt=0.1)
    moving = rig.camera_position()
    for _ in range(40):
        wp.set_camera(view, dt=0.1)
    assert np.linalg.norm(rig.camera_position() - wp.camera_position) < 0.005
    assert 0.0 < np.linalg.norm(moving - start) < np.linalg.norm(wp.camera_position - start)  # it flew
    with pytest.raises(UnknownChoiceError, match="floating, ur"):
        Workplace("pick", rig="gantry")


def test_the_environment_on_the_arms_passes_the_checker_and_observes_the_joints() -> None:
    made = gymnasium.make(
        "telecam/PickPlace-v0", task="pick", render_mode="rgb_array", render_width=160, render_height=90, rig="ur"
    )
    env = cast(PickPlaceEnv, made.unwrapped)
    try:
        check_env(env, skip_render_check=False)
        obs, _ = env.reset(seed=0)
        assert obs["joints"].shape == (12,) and env.observation_space.contains(obs)
        obs, *_ = env.step(np.array([-1.0, 0.0, 0.0, -0.5, 0.0], dtype=np.float32))
        assert np.allclose(obs["joints"], env.workplace.arm_joints(), atol=1e-6)
    finally:
        env.close()
    floating = PickPlaceEnv("pick", render_width=160, render_height=90)
    try:
        assert "joints" not in floating.observation_space.spaces
        with pytest.raises(ConfigError, match="rig='ur'"):
            floating.workplace.arm_joints()
    finally:
        floating.close()
