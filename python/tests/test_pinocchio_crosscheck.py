"""The Pinocchio cross-check of the URDF export (unittest; run by .ci/run).

The URDF written by `orchard-hand export urdf` for the built-in orchard hand loads in Pinocchio
(`import pinocchio`, the PyPI wheel `pin`, pinned in python/requirements.txt) with one joint per
movable joint of our model (`orchard-hand model --json`: `dof_count`) and one body frame per
link (`link_count`); the URDF's `<mimic>` (Pinocchio's parser ignores it by default and makes
the mimicking joint an independent one) is the model's coupling (`couplings` of `model --json`,
q_j = r_j u + o_j, read as follower = r_f / r_l (leader - o_l) + o_f; for the orchard hand
ring_swing = -1 index_swing);
and at 20 random configurations within the URDF's joint limits, with each mimicking joint set
from its leader by that coupling, every link frame's position from Pinocchio's forward
kinematics (`framesForwardKinematics`, world = the URDF's root link = hand frame H) equals ours
(`orchard-hand fk --config FILE --json`) to 1e-9 m, and its rotation matrix to 1e-9, link by
link. Pinocchio's URDF reader (urdfdom) does not read the `<capsule>` collision extension that the
export writes (the kinematic model does not use collision elements): the links whose collision
elements it reports as unparsable are exactly the links with a capsule, and the count is printed.

Skipped, with the reason, when `pinocchio` cannot be imported. The program is `$ORCHARD_HAND` if
set, else `target/debug/orchard-hand` (built with cargo when missing).
"""

import json
import os
import re
import tempfile
import unittest
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

try:
    import pinocchio as pin
except ImportError as e:  # the wheel is `pin`; see python/requirements.txt
    pin = None
    PIN_MISSING = f"pinocchio not importable ({e}); pip install -r python/requirements.txt"

import sys
sys.path.insert(0, str(Path(__file__).resolve().parent))  # run as a file or by discovery
from orchard_program import run  # noqa: E402
CONFIGS = 20
TOLERANCE_M = 1e-9


def load_quietly(urdf_path, log_path):
    """`pin.buildModelFromUrdf` with the C++ side's stderr (urdfdom's messages) sent to a file."""
    saved = os.dup(2)
    with open(log_path, "w") as log:
        os.dup2(log.fileno(), 2)
        try:
            return pin.buildModelFromUrdf(str(urdf_path))
        finally:
            os.dup2(saved, 2)
            os.close(saved)


def mimics(urdf_path):
    """Mimicking joint -> (leader, multiplier, offset), read from the URDF text."""
    out = {}
    for joint in ET.parse(urdf_path).getroot().iter("joint"):
        m = joint.find("mimic")
        if m is not None:
            out[joint.get("name")] = (
                m.get("joint"),
                float(m.get("multiplier", "1")),
                float(m.get("offset", "0")),
            )
    return out


@unittest.skipIf(pin is None, PIN_MISSING if pin is None else "")
class ExportedUrdfInPinocchio(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.urdf = Path(cls.tmp.name) / "orchard_hand.urdf"
        run(["export", "urdf", "--out", str(cls.urdf)])
        cls.log = Path(cls.tmp.name) / "urdfdom.log"
        cls.model = load_quietly(cls.urdf, cls.log)
        cls.summary = json.loads(run(["model", "--json"]))

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def joints(self):
        """Pinocchio's joints other than the universe: (name, joint model)."""
        m = self.model
        return [(m.names[j], m.joints[j]) for j in range(1, m.njoints)]

    def test_loads_with_our_joints_links_and_coupling(self):
        m = self.model
        joints = self.joints()
        self.assertEqual(len(joints), self.summary["dof_count"])
        for name, jm in joints:
            self.assertEqual(jm.nq, 1, f"{name}: a one-coordinate joint ({jm.shortname()})")
        bodies = [f.name for f in m.frames if f.type == pin.FrameType.BODY]
        self.assertEqual(len(bodies), self.summary["link_count"])
        expected = {}
        for c in self.summary["couplings"]:
            (leader, r_l, o_l), *followers = c["joints"]
            for name, r_f, o_f in followers:
                expected[name] = (leader, r_f / r_l, o_f - r_f * o_l / r_l)
        self.assertTrue(expected, "the orchard hand has a coupled swing")
        self.assertEqual(mimics(self.urdf), expected)
        print(f"Pinocchio {pin.__version__}: {len(joints)} joints, {len(bodies)} link frames")

    def test_only_capsule_collisions_are_left_unread(self):
        root = ET.parse(self.urdf).getroot()
        with_capsule = {
            link.get("name")
            for link in root.iter("link")
            if link.find("collision/geometry/capsule") is not None
        }
        unread = set(re.findall(r"collision element for Link \[([^\]]+)\]", self.log.read_text()))
        self.assertEqual(unread, with_capsule)
        print(f"urdfdom left the capsule collisions of {len(unread)} links unread")

    def test_link_positions_match_our_forward_kinematics(self):
        m = self.model
        d = m.createData()
        coupled = mimics(self.urdf)
        rng = np.random.default_rng(21)
        worst = worst_rot = 0.0
        with tempfile.TemporaryDirectory() as tmp:
            cfg = Path(tmp) / "q.json"
            for k in range(CONFIGS):
                q = {}
                for name, jm in self.joints():
                    lo = m.lowerPositionLimit[jm.idx_q]
                    hi = m.upperPositionLimit[jm.idx_q]
                    self.assertTrue(np.isfinite(lo) and np.isfinite(hi) and lo < hi, name)
                    q[name] = rng.uniform(lo, hi)
                for name, (leader, mult, offset) in coupled.items():
                    q[name] = mult * q[leader] + offset
                qv = pin.neutral(m)
                for name, jm in self.joints():
                    qv[jm.idx_q] = q[name]
                pin.framesForwardKinematics(m, d, qv)
                cfg.write_text(json.dumps(q))
                links = json.loads(run(["fk", "--config", str(cfg), "--json"]))["links"]
                self.assertEqual(len(links), self.summary["link_count"])
                for name, pose in links.items():
                    self.assertTrue(m.existFrame(name, pin.FrameType.BODY), name)
                    frame = d.oMf[m.getFrameId(name, pin.FrameType.BODY)]
                    gap = np.abs(frame.translation - np.array(pose["translation"])).max()
                    x, y, z, w = pose["rotation_xyzw"]
                    ours = pin.Quaternion(w, x, y, z).toRotationMatrix()
                    turn = np.abs(frame.rotation - ours).max()
                    worst = max(worst, gap)
                    worst_rot = max(worst_rot, turn)
                    self.assertLess(gap, TOLERANCE_M, f"config {k} link {name}")
                    self.assertLess(turn, 1e-9, f"config {k} link {name} rotation")
        print(
            f"orchard: {CONFIGS} configurations, {len(links)} links, worst gap {worst:.2e} m, "
            f"worst rotation entry {worst_rot:.2e}"
        )


if __name__ == "__main__":
    unittest.main(verbosity=2)
