"""Timelines (mp_gym.recording), videos (mp_gym.video) and gymnasium's RecordVideo on every env."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering; before MuJoCo is imported

import math

import numpy as np
import pytest

from mp_gym.asm import load_asm
from mp_gym.cli import main
from mp_gym.execution import run_fsm
from mp_gym.recording import Recorder, Recording, plot_recording
from mp_gym.robot.spec import CONTROL_PERIOD
from mp_gym.rollout import run_asm
from mp_gym.session import make_session
from mp_gym.translation import translate

#: A top grasp of a can that the plan believes at (0.05, 0.0); the real one stands 3 cm off.
GRASP = """<statemachine name="offset_grasp">
  <environment>
    <object name="can" shape="cylinder" size="0.033 0.06" mass="0.35" model="can">
      <position>0.05 0.0 0.06</position>
    </object>
  </environment>
  <state name="approach" type="move">
    <path><position object="can" offset="0 0 0.18"/></path>
    <movement>free</movement><hand_shape>open</hand_shape>
  </state>
  <state name="pregrasp" type="move">
    <path><position object="can" offset="0 0 0.11"/></path>
    <movement>guarded</movement><hand_shape>cylindrical</hand_shape>
  </state>
  <state name="grasp" type="grasp"><hand_shape>cylindrical</hand_shape></state>
  <state name="done" type="success"/>
  <state name="failed" type="failure"/>
  <transition origin="approach" destination="pregrasp"><success/></transition>
  <transition origin="pregrasp" destination="grasp"><success/></transition>
  <transition origin="grasp" destination="done"><success/></transition>
</statemachine>"""

#: One short move: a video of it renders in a few seconds.
SHORT = """<statemachine name="short_move">
  <state name="nudge" type="move">
    <path><position>0.0 0.0 0.40</position></path><movement>free</movement>
  </state>
  <state name="done" type="success"/>
  <state name="failed" type="failure"/>
  <transition origin="nudge" destination="done"><success/></transition>
</statemachine>"""


@pytest.fixture(scope="module")
def offset_grasp():
    """(recording, object position in the world) of the robust grasp with the 3 cm error."""
    from mp_gym.world import ObjectPlacement

    asm = load_asm(GRASP)
    session = make_session("tombatossals", objects=[ObjectPlacement("can", (0.08, 0.0))])
    recorder = Recorder(asm=asm.name)
    trace = run_fsm(translate(asm, session.factory()), session.plant, on_tick=recorder.on_tick)
    assert [s.state for s in trace.steps] == ["approach", "pregrasp", "grasp"]
    return recorder.recording(), session


def test_alignment_acts_on_wrist_torque_and_moves_the_hand_sideways(offset_grasp):
    rec, _ = offset_grasp
    threshold = rec.meta["thresholds"]["grasp"]["torque_threshold"]
    alignment = rec.mask(state="grasp", phase="alignment")
    assert alignment.any(), rec.phase_names
    t_y = rec.wrench_tared[alignment, 4]
    above = np.abs(t_y) > threshold
    assert above.any(), f"max |T_y| in alignment {np.abs(t_y).max():.3f} <= T_t {threshold}"
    # Eq. 1: the correction moves the hand along its x axis, towards the sign of T_y
    first = np.flatnonzero(alignment)[np.flatnonzero(above)[0]]
    in_grasp = np.flatnonzero(rec.mask(state="grasp"))
    lateral = rec.lateral_displacement(first)[in_grasp[in_grasp >= first]]
    sign = np.sign(rec.wrench_tared[first, 4])
    assert (sign * lateral[:, 0]).max() > 0.015, lateral[:, 0].min()


def test_alignment_moves_towards_the_real_object(offset_grasp):
    rec, session = offset_grasp
    start = np.flatnonzero(rec.mask(state="grasp"))[0]
    rot = rec.tcp_rot[start]
    obj, _ = session.info.object_pose(session.data, "can")
    before = ((obj - rec.tcp_pos[start]) @ rot)[:2]
    after = ((obj - rec.tcp_pos[np.flatnonzero(rec.mask(state="grasp"))[-1]]) @ rot)[:2]
    assert np.linalg.norm(before) > 0.02  # the error was there
    assert np.linalg.norm(after) < np.linalg.norm(before)


def test_recording_fields_and_roundtrip(offset_grasp, tmp_path):
    rec, _ = offset_grasp
    n = len(rec)
    period = rec.meta["control_period"]
    assert np.allclose(np.diff(rec.t), period)  # one row per control tick
    assert rec.wrench.shape == (n, 6) and rec.finger_forces.shape == (n, len(rec.fingers))
    assert rec.finger_angles.shape == (n, len(rec.angle_labels)) and rec.tcp_rot.shape == (n, 3, 3)
    assert len(rec.fingers) == 3  # Tombatossals' hand
    assert [s[0] for s in rec.segments("state")] == ["approach", "pregrasp", "grasp"]
    assert rec.finger_forces[rec.mask(state="grasp")].max() > 1.0  # the fingers touched
    path = rec.save(tmp_path / "grasp.npz")
    back = Recording.load(path)
    assert back.state_names == rec.state_names and back.phase_names == rec.phase_names
    assert back.meta == rec.meta
    for name in ("t", "wrench", "wrench_tared", "finger_forces", "tcp_pos", "state", "phase"):
        np.testing.assert_array_equal(getattr(back, name), getattr(rec, name))
    out = plot_recording(back, tmp_path / "grasp.png", states=["grasp"])
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_recording_leaves_the_run_unchanged():
    plain = run_asm(SHORT, "tombatossals", seed=3)
    recorder = Recorder()
    recorded = run_asm(SHORT, "tombatossals", seed=3, record=recorder)
    period = recorder.meta["control_period"]
    assert len(recorder) == round(sum(s.sim_time for s in recorded.steps) / period)
    assert [(s.state, s.event, s.sim_time, s.physics_steps) for s in plain.steps] == [
        (s.state, s.event, s.sim_time, s.physics_steps) for s in recorded.steps
    ]


def test_cli_run_record_and_plot(tmp_path, capsys):
    asm = tmp_path / "short.xml"
    asm.write_text(SHORT)
    npz, png = tmp_path / "t.npz", tmp_path / "t.png"
    assert main(["run", str(asm), "--embodiment", "melfa", "--record", str(npz)]) == 0
    assert Recording.load(npz).meta["embodiment"] == "melfa"
    assert main(["plot", str(npz), "-o", str(png)]) == 0
    assert png.stat().st_size > 10_000
    assert main(["plot", str(npz), "-o", str(png), "--state", "nope"]) == 2
    assert "unknown state 'nope'" in capsys.readouterr().err
    (tmp_path / "junk.npz").write_bytes(b"not a recording")
    assert main(["plot", str(tmp_path / "junk.npz"), "-o", str(png)]) == 2


# -- video -----------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def egl():
    from mp_gym.errors import MpGymError
    from mp_gym.video import offscreen_renderer

    session = make_session("melfa")
    try:
        offscreen_renderer(session.model, 48, 64).close()
    except MpGymError as exc:
        pytest.skip(f"no offscreen OpenGL here: {exc}")


def test_video_has_the_expected_frames_and_an_overlay(egl, tmp_path):
    import imageio.v2 as imageio

    out = tmp_path / "short.mp4"
    trace = run_asm(SHORT, "melfa", video=out)
    assert trace.outcome == "success"
    sim = sum(s.sim_time for s in trace.steps)
    fps, hold, first_tick = 30, 15, CONTROL_PERIOD
    expected = math.floor((sim - first_tick) * fps + 1e-6) + 1 + hold
    reader = imageio.get_reader(out)
    frames = [f for f in reader]
    assert reader.get_meta_data()["fps"] == fps
    assert len(frames) == expected
    assert frames[0].shape == (480, 640, 3)
    band = frames[0][:30].astype(float)
    assert band.mean() < frames[0][60:].mean()  # the dark text band at the top
    assert band.max() > 200  # with white text in it


def test_an_interrupted_video_is_left_named_as_partial(egl, tmp_path):
    out = tmp_path / "cut.mp4"
    ticks = []

    def interrupt(context, state):
        ticks.append(state.name)
        if len(ticks) == 3:
            raise KeyboardInterrupt  # Ctrl-C on the way

    with pytest.raises(KeyboardInterrupt):
        run_asm(SHORT, "melfa", video=out, on_tick=interrupt)
    assert not out.exists()  # nothing valid-looking under the name asked for
    assert (tmp_path / "cut.partial.mp4").stat().st_size > 0
    trace = run_asm(SHORT, "melfa", video=out)  # a complete run renames it
    assert trace.outcome == "success" and out.exists()
    assert not (tmp_path / "cut.partial.mp4").exists()


def test_record_video_wrapper_works_on_every_env(egl, tmp_path):
    pytest.importorskip("moviepy", reason="gymnasium's RecordVideo writes through moviepy")
    import gymnasium as gym
    from gymnasium.wrappers import RecordVideo

    import mp_gym  # noqa: F401  (registers the env IDs)
    from mp_gym.envs.registration import ENV_IDS

    for env_id in ENV_IDS:
        env = RecordVideo(
            gym.make(env_id, render_mode="rgb_array"),
            str(tmp_path / env_id),
            episode_trigger=lambda _: True,
            disable_logger=True,
        )
        env.reset(seed=0)
        if env_id.startswith("GraspRobustness-Tombatossals"):
            env.step(env.action_space.sample())
        env.close()
        videos = list((tmp_path / env_id).glob("*.mp4"))
        assert len(videos) == 1 and videos[0].stat().st_size > 1000, env_id


def _render_in_child(queue) -> None:
    from mp_gym.video import offscreen_renderer

    session = make_session("melfa")
    try:
        offscreen_renderer(session.model, 48, 64).close()
        queue.put("rendered")
    except Exception as exc:
        queue.put(f"{type(exc).__name__}: {exc}")


def test_rendering_in_a_process_forked_after_egl_is_an_error_not_a_hang(egl):
    """A process forked after its parent rendered through EGL blocks forever on its first EGL
    call (Gymnasium's async vector envs fork by default): it is refused, naming the cure."""
    import multiprocessing

    if os.environ.get("MUJOCO_GL", "").lower() != "egl":
        pytest.skip("the guard is EGL's; this process renders through another backend")
    context = multiprocessing.get_context("fork")
    queue = context.Queue()
    child = context.Process(target=_render_in_child, args=(queue,))
    child.start()
    try:
        message = queue.get(timeout=120)
    finally:
        child.join(timeout=10)
        if child.is_alive():
            child.kill()
    assert message.startswith("MpGymError") and "'spawn'" in message, message
    spawned = multiprocessing.get_context("spawn")
    queue = spawned.Queue()
    child = spawned.Process(target=_render_in_child, args=(queue,))
    child.start()
    try:
        assert queue.get(timeout=120) == "rendered"  # a fresh process renders as the cure says
    finally:
        child.join(timeout=10)
