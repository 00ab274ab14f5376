"""Regenerate the README's figures (headless; about a minute on two CPU cores).

    python baselines/make_figures.py [--out docs] [--video OUT.mp4]

- ``docs/asm_pick_and_place.svg`` (Graphviz, where ``dot`` is installed) and ``.md`` (Mermaid):
  the library's pick-and-place ASM with the path of one run on Tombatossals highlighted.
- ``docs/robust_grasp_timeline.png``: the robust grasp (Sec. 4.1, Fig. 4-6) of a can that stands
  3 cm off the pose the plan believes: wrist wrench, tactile, finger joints and the hand's
  sideways correction over time, with the controller phases marked.
- ``docs/video_still.png``: a frame of that run's video (``--video`` keeps the MP4), at the
  alignment phase's correction, with the state / event overlay.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import mp_gym.numerics  # noqa: F401  (first: pins the CPU-chosen kernels before NumPy loads)

import numpy as np

#: The plan believes the can at (0.05, 0.0); the real can stands OFFSET metres away along x.
OFFSET = 0.03
GRASP_ASM = """<statemachine name="offset_grasp">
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
  <state name="lift" type="transport">
    <path><position object="can" offset="0 0 0.20"/></path><movement>guarded</movement>
  </state>
  <state name="done" type="success"/>
  <state name="failed" type="failure"/>
  <transition origin="approach" destination="pregrasp"><success/></transition>
  <transition origin="pregrasp" destination="grasp"><success/></transition>
  <transition origin="grasp" destination="lift"><success/><grasp_stable/></transition>
  <transition origin="grasp" destination="failed"><success/></transition>
  <transition origin="lift" destination="done"><success/><grasp_stable/></transition>
  <transition origin="lift" destination="failed"><grasp_lost/></transition>
</statemachine>"""


def asm_figure(out: Path) -> list[Path]:
    from mp_gym.draw import dot_available, draw
    from mp_gym.paths import asm_dir
    from mp_gym.rollout import run_asm

    path = asm_dir() / "pick_and_place.xml"
    trace = run_asm(path, "tombatossals", seed=0).to_dict()
    written = [out / "asm_pick_and_place.md"]
    draw(path, written[0], trace=trace)
    if dot_available():
        written.append(out / "asm_pick_and_place.svg")
        draw(path, written[-1], trace=trace)
    else:
        print("note: Graphviz 'dot' missing: asm_pick_and_place.svg not redrawn", file=sys.stderr)
    return written


def offset_grasp(out: Path, video: Path) -> list[Path]:
    import imageio.v2 as imageio
    import mujoco

    from mp_gym.asm import load_asm
    from mp_gym.execution import Trace, run_fsm
    from mp_gym.recording import Recorder, plot_recording
    from mp_gym.session import make_session
    from mp_gym.translation import translate
    from mp_gym.video import VideoRecorder
    from mp_gym.world import ObjectPlacement

    asm = load_asm(GRASP_ASM)
    believed = asm.item("can").position
    real = (believed[0] + OFFSET, believed[1])
    session = make_session("tombatossals", objects=[ObjectPlacement("can", real)], seed=0)
    fsm = translate(asm, session.factory())
    trace = Trace(fsm.asm, fsm.embodiment)
    camera = mujoco.MjvCamera()
    camera.lookat[:] = (believed[0], believed[1], 0.12)
    camera.distance, camera.azimuth, camera.elevation = 0.9, 135.0, -22.0
    recorder = Recorder(asm=asm.name)
    film = VideoRecorder(session.model, session.data, video, trace=trace, camera=camera)

    def on_tick(context, state):
        recorder.on_tick(context, state)
        film.on_tick(context, state)

    try:
        run_fsm(fsm, session.plant, trace=trace, on_tick=on_tick)
    finally:
        film.close()
    path = ", ".join(f"{s.state} -> {s.event}" for s in trace.steps)
    print(f"offset grasp: {trace.outcome}: {path}")
    rec = recorder.recording()
    timeline = out / "robust_grasp_timeline.png"
    plot_recording(
        rec,
        timeline,
        states=["grasp"],
        title=f"Robust grasp (Sec. 4.1) on Tombatossals of a can {OFFSET * 100:.0f} cm off its "
        f"believed pose (run: {trace.outcome})\nwrist wrench tared as the controller reads it",
    )
    # the still: shortly after the wrist torque first passes T_t in the alignment phase
    threshold = rec.meta["thresholds"]["grasp"]["torque_threshold"]
    align = rec.mask(state="grasp", phase="alignment")
    over = np.flatnonzero(align & (np.abs(rec.wrench_tared[:, 4]) > threshold))
    when = float(rec.t[over[0]]) + 0.15 if len(over) else float(rec.t[align][0])
    index = math.floor((when - rec.t[0]) * film.fps + 1e-6)
    still = out / "video_still.png"
    reader = imageio.get_reader(video)
    imageio.imwrite(still, reader.get_data(index))
    reader.close()
    return [timeline, still]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default=str(Path(__file__).resolve().parents[1] / "docs"))
    parser.add_argument("--video", help="keep the offset grasp's MP4 here")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        video = Path(args.video) if args.video else Path(tmp) / "offset_grasp.mp4"
        written = asm_figure(out) + offset_grasp(out, video)
    for path in written:
        print(f"wrote {path}")
    print(f"{time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
