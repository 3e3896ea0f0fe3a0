"""The MuJoCo cross-check of the MJCF export (unittest; run by .ci/run).

For the orchard, Allegro and Shadow hands: the MJCF written by `orchard-hand export mjcf` loads
in MuJoCo; at 20 random configurations MuJoCo's body positions (world = hand frame H) equal our
forward kinematics (`orchard-hand fk --config FILE --json`) to 1e-9 m, body by body; and the
orchard hand's coupled swing actuator moves both the index and the ring finger, in opposite
directions, through the exported `<equality>` and position actuator.

The program is `$ORCHARD_HAND` if set, else `target/debug/orchard-hand` (built with cargo when
missing).
"""

import json
import tempfile
import unittest
from pathlib import Path

import mujoco
import numpy as np

import sys
sys.path.insert(0, str(Path(__file__).resolve().parent))  # run as a file or by discovery
from orchard_program import ROOT, run  # noqa: E402
HANDS = {
    "orchard": None,
    "allegro": ROOT / "tests/data/urdf/allegro_hand_r.urdf",
    "shadow": ROOT / "tests/data/urdf/shadowhand.urdf",
}
CONFIGS = 20
TOLERANCE_M = 1e-9


def model_args(hand):
    return [] if HANDS[hand] is None else ["--model", str(HANDS[hand])]


class Exported:
    """A hand exported to MJCF and loaded in MuJoCo."""

    def __init__(self, hand, tmp):
        path = Path(tmp) / f"{hand}.xml"
        run(["export", "mjcf", *model_args(hand), "--out", str(path)])
        self.model = mujoco.MjModel.from_xml_path(str(path))
        self.data = mujoco.MjData(self.model)


def random_configuration(m, rng):
    """Joint name -> position within the range; equality-coupled joints follow their leader."""
    q = {}
    for j in range(m.njnt):
        lo, hi = m.jnt_range[j] if m.jnt_limited[j] else (-np.pi, np.pi)
        q[mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j)] = rng.uniform(lo, hi)
    for e in range(m.neq):
        if m.eq_type[e] == mujoco.mjtEq.mjEQ_JOINT:
            j1 = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, m.eq_obj1id[e])
            j2 = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, m.eq_obj2id[e])
            c = m.eq_data[e]
            q[j1] = c[0] + c[1] * q[j2]
    return q


class ExportLoadsInMujoco(unittest.TestCase):
    def test_every_hand_loads_with_its_joints_and_actuators(self):
        with tempfile.TemporaryDirectory() as tmp:
            for hand in HANDS:
                with self.subTest(hand=hand):
                    ex = Exported(hand, tmp)
                    summary = json.loads(run(["model", *model_args(hand), "--json"]))
                    self.assertEqual(ex.model.njnt, summary["dof_count"])
                    self.assertEqual(ex.model.nu, summary["actuator_count"])
                    self.assertEqual(ex.model.nbody - 1, summary["link_count"])


class BodyPositionsMatchOurForwardKinematics(unittest.TestCase):
    def test_twenty_random_configurations_per_hand(self):
        rng = np.random.default_rng(20)
        with tempfile.TemporaryDirectory() as tmp:
            for hand in HANDS:
                ex = Exported(hand, tmp)
                m, d = ex.model, ex.data
                worst = 0.0
                for k in range(CONFIGS):
                    q = random_configuration(m, rng)
                    for name, value in q.items():
                        d.qpos[m.jnt_qposadr[m.joint(name).id]] = value
                    mujoco.mj_kinematics(m, d)
                    cfg = Path(tmp) / "q.json"
                    cfg.write_text(json.dumps(q))
                    ours = json.loads(run(["fk", *model_args(hand), "--config", str(cfg), "--json"]))
                    links = ours["links"]
                    self.assertEqual(len(links), m.nbody - 1)
                    for name, pose in links.items():
                        gap = np.abs(d.xpos[m.body(name).id] - np.array(pose["translation"])).max()
                        worst = max(worst, gap)
                        self.assertLess(gap, TOLERANCE_M, f"{hand} config {k} body {name}")
                print(f"{hand}: {CONFIGS} configurations, {m.nbody - 1} bodies, worst gap {worst:.2e} m")


class CoupledSwingMovesBothFingers(unittest.TestCase):
    def test_the_swing_actuator_opens_index_and_ring(self):
        with tempfile.TemporaryDirectory() as tmp:
            ex = Exported("orchard", tmp)
        m, d = ex.model, ex.data
        m.opt.gravity[:] = 0.0
        d.ctrl[m.actuator("index_ring_swing").id] = 0.2
        mujoco.mj_forward(m, d)
        for _ in range(3000):
            mujoco.mj_step(m, d)
        index = d.qpos[m.jnt_qposadr[m.joint("index_swing").id]]
        ring = d.qpos[m.jnt_qposadr[m.joint("ring_swing").id]]
        print(f"swing command 0.2 rad: index_swing {index:+.4f} rad, ring_swing {ring:+.4f} rad")
        # u = -q_index (gear -1), q_ring = -q_index: both open away from the middle finger.
        self.assertAlmostEqual(index, -0.2, delta=0.02)
        self.assertAlmostEqual(ring, 0.2, delta=0.02)
        self.assertAlmostEqual(ring, -index, delta=1e-3)


class GraspSceneStartsInThePlannedGrasp(unittest.TestCase):
    """`export mjcf --gesture two_finger_pinch --object cherry_tomato_26` (Table 2 group a)."""

    def test_keyframe_holds_the_plan_and_mujoco_measures_the_planned_contact_gaps(self):
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "scene.xml"
            args = ["export", "mjcf", "--gesture", "two_finger_pinch", "--object", "cherry_tomato_26"]
            scene = json.loads(run([*args, "--json"]))
            path.write_text(scene["mjcf"]["text"])
            m = mujoco.MjModel.from_xml_path(str(path))
        d = mujoco.MjData(m)
        mujoco.mj_resetDataKeyframe(m, d, m.key("grasp").id)
        mujoco.mj_forward(m, d)
        plan = scene["plan"]
        # The hand's free base starts on its mocap target, so the weld starts unstretched.
        palm, target = m.body("palm").id, m.body("hand_target").id
        np.testing.assert_allclose(d.xpos[palm], d.mocap_pos[m.body_mocapid[target]], atol=1e-12)
        np.testing.assert_allclose(d.xquat[palm], d.mocap_quat[m.body_mocapid[target]], atol=1e-12)
        for name, value in plan["configuration"].items():
            self.assertEqual(d.qpos[m.jnt_qposadr[m.joint(name).id]], value, name)
        obj = [g for g in range(m.ngeom) if m.geom_bodyid[g] == m.body("object").id]
        for c in plan["contacts"]:
            link = m.body(c["link"]).id
            geoms = [g for g in range(m.ngeom) if m.geom_bodyid[g] == link]
            dist = min(
                mujoco.mj_geomDistance(m, d, g, o, 0.01, None) for g in geoms for o in obj
            )
            print(f"{c['link']}: planned gap {c['gap'] * 1e3:+.4f} mm, MuJoCo {dist * 1e3:+.4f} mm")
            self.assertAlmostEqual(dist, c["gap"], delta=1e-6)


if __name__ == "__main__":
    unittest.main(verbosity=2)
