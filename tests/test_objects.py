"""The household objects: conventions, masses, rest on the table, fit a 60 mm grasp."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

from mp_gym.world import ObjectPlacement, available_objects, build_world, objects_dir

# kind -> mass (kg), as in envs/assets/objects/README.md
MASSES = {
    "ball": 0.06,
    "bottle": 0.40,
    "can": 0.35,
    "glass": 0.20,
    "juice_box": 0.22,
    "marker": 0.015,
    "mug": 0.32,
    "speaker": 0.35,
    "sponge": 0.025,
    "weight": 0.50,
}

TABLE = """
<mujoco model="table only">
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="50"/>
  <worldbody>
    <geom name="table" type="box" size="0.6 0.45 0.02" pos="0 0 -0.02" condim="3"
          friction="0.5 0.005 0.0001"/>
  </worldbody>
</mujoco>
"""


@pytest.fixture(scope="module")
def table_scene(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("scene") / "table.xml"
    path.write_text(TABLE)
    return path


def test_the_ten_objects_are_there() -> None:
    assert available_objects() == sorted(MASSES)


@pytest.mark.parametrize("kind", sorted(MASSES))
def test_object_follows_the_conventions(kind: str) -> None:
    model = mujoco.MjModel.from_xml_path(str(objects_dir() / f"{kind}.xml"))
    body = model.body(kind)
    assert model.nbody == 2 and body.id == 1
    assert model.njnt == 1 and int(model.jnt_type[0]) == int(mujoco.mjtJoint.mjJNT_FREE)
    assert model.site(f"{kind}_centre").bodyid[0] == body.id
    assert model.body_subtreemass[body.id] == pytest.approx(MASSES[kind], rel=1e-6)
    # rolling and torsional friction (condim 6) on the objects that roll
    rolls = kind in ("ball", "bottle", "can", "glass", "marker", "mug")
    for g in range(model.ngeom):
        assert model.geom_condim[g] == (6 if rolls else 3)
        assert model.geom_friction[g] == pytest.approx([0.5, 0.005, 0.0001])


@pytest.mark.parametrize("kind", sorted(MASSES))
def test_object_rests_on_the_table_and_fits_a_60mm_grasp(kind: str, table_scene: Path) -> None:
    model, info = build_world(table_scene, [ObjectPlacement(kind, (0.0, 0.0))])
    obj = info.object(kind)
    width = min(obj.extent_upper[k] - obj.extent_lower[k] for k in (0, 1))
    assert width <= 0.060  # top-down grasp across its narrow side
    assert obj.extent_lower[2] + model.body_pos[obj.body_id][2] == pytest.approx(0.0, abs=1e-9)

    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    pos0, quat0 = info.object_pose(data, kind)
    mujoco.mj_step(model, data, 500)  # 1 s
    pos, quat = info.object_pose(data, kind)
    assert all(w.number == 0 for w in data.warning)
    assert np.linalg.norm(pos - pos0) < 0.002
    assert abs(abs(np.dot(quat, quat0)) - 1.0) < 1e-4  # did not tip or turn
    assert np.linalg.norm(data.qvel[obj.qvel_adr : obj.qvel_adr + 6]) < 0.01
