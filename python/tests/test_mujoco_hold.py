"""The MuJoCo hold test of the Table 2 grasps (unittest; run by .ci/run).

For each Table 2 group, the scene of `orchard-hand export mjcf --gesture G --object O --json`
(its report carries the plan it was made from: `status` and `load_cases`, the same as
`orchard-hand grasp plan --gesture G --object O --json`) is simulated in MuJoCo:

1. The base. The exported scene's hand root `palm` is a free body welded (`solref` 5 ms) to the
   mocap body `hand_target` (a mocap body moved by hand would carry no velocity into its
   contacts, and friction would hold the object still in the world while the hand moves away);
   the target is what moves.
2. Settling, from the keyframe `grasp` (planned joints, `ctrl` = planned actuator positions plus
   the held grip's squeeze), gravity on: for 1 s the object is held kinematically at its
   planned pose (its free joint's position reset and velocity zeroed every step) while the
   position servos press the fingers onto it; then it is released and settles for 0.5 s.
3. The six moves, each from the settled state: the target accelerates at |a| = 1.8 m/s² along the
   load case's direction in H (±x, ±y, ±z of the hand frame, as `acceleration_h`) over 0.3 m
   (0.577 s, to 1.04 m/s), then coasts 0.1 s at that speed (no deceleration, so each move loads
   one direction). The object's pose in the hand's root frame is compared, every step, with its
   settled pose: MuJoCo says "held" when the largest translation stays under 5 mm and the largest
   rotation under 5 deg.

Asserted (truths): every scene loads and simulates without instability (no bad-acceleration
warning, finite state) with the hand tracking its target to 1 mm and reaching each move's speed;
the two-finger pinch a, the simplest grasp, settles in the hand (object touching at least two
hand bodies, within 10 mm of its planned position). For every other group, whether MuJoCo keeps
the object through the settle and the moves is compared with our verdicts, not asserted: a stable
plan whose object MuJoCo drops during the settle counts as six disagreements. MuJoCo's verdicts are
printed next to ours (`holds` of each load case; a plan that is not stable counts as not holding)
with the number of agreements (README, "The MuJoCo and Pinocchio cross-checks", explains the
disagreements).

Groups: `ORCHARD_HOLD_GROUPS` (comma-separated letters, or `all`, the default: the nine groups take
about 10 s with the test-profile build). The program is `$ORCHARD_HAND` if set, else
`target/debug/orchard-hand` (built with cargo when missing).
"""

import json
import os
import subprocess
import unittest
from pathlib import Path

import mujoco
import numpy as np

import sys
sys.path.insert(0, str(Path(__file__).resolve().parent))  # run as a file or by discovery
from orchard_program import ROOT, program  # noqa: E402
# Table 2 of the paper (`orchard-hand grasp plan --table2`): group -> (gesture, object).
TABLE2 = {
    "a": ("two_finger_pinch", "cherry_tomato_26"),
    "b": ("three_finger_pinch", "small_citrus_38"),
    "c": ("four_finger_pinch", "large_citrus_61"),
    "d": ("three_finger_grasp", "large_citrus_61"),
    "e": ("four_finger_grasp", "ugly_orange_90"),
    "f": ("palm_grasp", "small_citrus_58"),
    "g": ("branch_grasp", "branch_8"),
    "h": ("three_finger_tool_grasp", "scissors"),
    "i": ("four_finger_tool_grasp", "pruning_shears"),
}
DEFAULT_GROUPS = "all"
ACCELERATION = 1.8  # m/s², when a plan has no load cases
DISTANCE_M = 0.3
COAST_S = 0.1
HOLD_S = 1.0
SETTLE_S = 0.5
NOT_EJECTED_M = 10e-3
HELD_M = 5e-3
HELD_DEG = 5.0
TRACKING_M = 1e-3
DIRECTIONS = [("+x", [1, 0, 0]), ("-x", [-1, 0, 0]), ("+y", [0, 1, 0]),
              ("-y", [0, -1, 0]), ("+z", [0, 0, 1]), ("-z", [0, 0, -1])]


def groups():
    spec = os.environ.get("ORCHARD_HOLD_GROUPS", DEFAULT_GROUPS).strip()
    return list(TABLE2) if spec == "all" else [g.strip() for g in spec.split(",") if g.strip()]


def export_scene(gesture, obj):
    """The scene report, or (None, stderr) when the export fails."""
    args = [program(), "export", "mjcf", "--gesture", gesture, "--object", obj, "--json"]
    out = subprocess.run(args, cwd=ROOT, capture_output=True, text=True)
    if out.returncode != 0:
        return None, out.stderr.strip()
    return json.loads(out.stdout), None


class Scene:
    """An exported scene in its keyframe `grasp`: the hand's root `palm` is a free body welded to
    the mocap target `hand_target`."""

    def __init__(self, text):
        m = self.model = mujoco.MjModel.from_xml_string(text)
        d = self.data = mujoco.MjData(m)
        mujoco.mj_resetDataKeyframe(m, d, m.key("grasp").id)
        mujoco.mj_forward(m, d)
        self.palm, self.obj = m.body("palm").id, m.body("object").id
        j = m.joint("object").id
        self.obj_q, self.obj_v = m.jnt_qposadr[j], m.jnt_dofadr[j]

    def relative(self, d=None):
        """The object's position and rotation in the hand's root frame H."""
        d = d or self.data
        r = d.xmat[self.palm].reshape(3, 3)
        return r.T @ (d.xpos[self.obj] - d.xpos[self.palm]), r.T @ d.xmat[self.obj].reshape(3, 3)

    def touching(self):
        """Hand bodies in contact with the object."""
        d, m = self.data, self.model
        out = set()
        for i in range(d.ncon):
            b = m.geom_bodyid[d.contact[i].geom1], m.geom_bodyid[d.contact[i].geom2]
            if self.obj in b:
                out.add(b[0] if b[1] == self.obj else b[1])
        return out

    def tracking(self):
        return np.linalg.norm(self.data.xpos[self.palm] - self.data.mocap_pos[0])

    def sound(self):
        d = self.data
        return (d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number == 0
                and np.all(np.isfinite(d.qpos)) and np.all(np.isfinite(d.qvel)))


def gap(a, b):
    """Translation (m) and rotation (deg) between two relative poses."""
    c = (np.trace(a[1].T @ b[1]) - 1.0) / 2.0
    return np.linalg.norm(b[0] - a[0]), np.degrees(np.arccos(np.clip(c, -1.0, 1.0)))


def simulate(scene, cases):
    """Settle, then the moves; returns the settle record and one record per case."""
    m, d = scene.model, scene.data
    dt = m.opt.timestep
    planned = scene.relative()
    q_obj = d.qpos[scene.obj_q:scene.obj_q + 7].copy()
    worst_tracking = 0.0
    for _ in range(round(HOLD_S / dt)):
        d.qpos[scene.obj_q:scene.obj_q + 7] = q_obj
        d.qvel[scene.obj_v:scene.obj_v + 6] = 0.0
        mujoco.mj_step(m, d)
        worst_tracking = max(worst_tracking, scene.tracking())
    for _ in range(round(SETTLE_S / dt)):
        mujoco.mj_step(m, d)
        worst_tracking = max(worst_tracking, scene.tracking())
    settled = scene.relative()
    drift = gap(planned, settled)
    settle = {"drift_m": drift[0], "drift_deg": drift[1], "touching": len(scene.touching()),
              "sound": scene.sound(), "tracking_m": worst_tracking}
    start = mujoco.MjData(m)
    start.qpos[:], start.qvel[:], start.act[:] = d.qpos, d.qvel, d.act
    start.ctrl[:], start.time = d.ctrl, d.time
    start.mocap_pos[:], start.mocap_quat[:] = d.mocap_pos, d.mocap_quat
    w_from_h = d.xmat[scene.palm].reshape(3, 3).copy()
    records = []
    for label, a_h in cases:
        scene.data = d = mujoco.MjData(m)
        d.qpos[:], d.qvel[:], d.act[:] = start.qpos, start.qvel, start.act
        d.ctrl[:], d.time = start.ctrl, start.time
        d.mocap_pos[:], d.mocap_quat[:] = start.mocap_pos, start.mocap_quat
        mujoco.mj_forward(m, d)
        a = np.linalg.norm(a_h)
        direction = w_from_h @ (np.asarray(a_h, float) / a)
        t_end = np.sqrt(2.0 * DISTANCE_M / a)
        speed = a * t_end
        p0 = d.mocap_pos[0].copy()
        moved, turned, lag = 0.0, 0.0, 0.0
        base = m.jnt_dofadr[m.joint("hand_base").id]
        reached = None
        for k in range(1, round((t_end + COAST_S) / dt) + 1):
            t = k * dt
            s = 0.5 * a * t * t if t <= t_end else DISTANCE_M + speed * (t - t_end)
            d.mocap_pos[0] = p0 + s * direction
            mujoco.mj_step(m, d)
            g = gap(settled, scene.relative())
            moved, turned = max(moved, g[0]), max(turned, g[1])
            lag = max(lag, scene.tracking())
            if reached is None and t >= t_end:
                reached = d.qvel[base:base + 3] @ direction
        records.append({"label": label, "moved_m": moved, "turned_deg": turned,
                        "held": moved < HELD_M and turned < HELD_DEG, "sound": scene.sound(),
                        "speed": reached, "target_speed": speed, "lag_m": lag})
    return settle, records


class TableTwoGraspsUnderBaseAcceleration(unittest.TestCase):
    def test_each_group_settles_then_mujoco_and_we_judge_six_moves(self):
        rows, agree, total = [], 0, 0
        settled = set()
        for g in groups():
            gesture, obj = TABLE2[g]
            with self.subTest(group=g):
                report, error = export_scene(gesture, obj)
                if report is None:
                    print(f"{g} {gesture} / {obj}: no scene ({error})")
                    continue
                plan = report["plan"]
                status = plan["status"]["status"]
                stable = status == "stable"
                scene = Scene(report["mjcf"]["text"])
                cases = [(c["label"].split()[0], c["acceleration_h"]) for c in plan["load_cases"]]
                ours = [stable and c["holds"] for c in plan["load_cases"]]
                if not cases:
                    cases = [(f"{s}_h", np.array(v) * ACCELERATION) for s, v in DIRECTIONS]
                    ours = [False] * len(cases)
                settle, records = simulate(scene, cases)
                print(
                    f"{g} {gesture} / {obj}: plan {status}; settled {settle['drift_m'] * 1e3:.2f} mm, "
                    f"{settle['drift_deg']:.2f} deg from the plan, {settle['touching']} hand bodies "
                    f"touching; hand tracking within {settle['tracking_m'] * 1e3:.3f} mm"
                )
                self.assertTrue(settle["sound"], f"{g}: unstable during the settle")
                self.assertLess(settle["tracking_m"], TRACKING_M, f"{g}: the hand left its target")
                kept = settle["touching"] >= 2 and settle["drift_m"] < NOT_EJECTED_M
                if kept:
                    settled.add(g)
                elif stable:
                    print("  MuJoCo drops the object during the settle; ours: stable  <- differ")
                for r, o in zip(records, ours):
                    self.assertTrue(r["sound"], f"{g} {r['label']}: unstable")
                    self.assertAlmostEqual(
                        r["speed"], r["target_speed"], delta=0.02 * r["target_speed"],
                        msg=f"{g} {r['label']}: the hand did not reach the move's speed",
                    )
                    same = r["held"] == o
                    agree += same
                    total += 1
                    rows.append((g, r["label"], r["held"], o, same))
                    print(
                        f"  {r['label']:>5}: MuJoCo {'held' if r['held'] else 'lost'} "
                        f"({r['moved_m'] * 1e3:8.2f} mm, {r['turned_deg']:6.2f} deg), "
                        f"ours {'holds' if o else 'does not hold'}{'' if same else '  <- differ'}; "
                        f"hand {r['speed']:.3f} m/s at 0.3 m (target {r['target_speed']:.3f}), "
                        f"lag {r['lag_m'] * 1e3:.1f} mm"
                    )
        print(f"agreements: {agree} of {total} (groups {','.join(groups())})")
        self.assertGreater(total, 0, "no case simulated")
        # The scene mechanics hold the simplest grasp: the two-finger pinch of the cherry tomato
        # settles in the hand (object touching two hand bodies, within 10 mm of its plan).
        if "a" in groups():
            self.assertIn("a", settled, "the two-finger pinch a does not settle in MuJoCo")


if __name__ == "__main__":
    unittest.main(verbosity=2)
