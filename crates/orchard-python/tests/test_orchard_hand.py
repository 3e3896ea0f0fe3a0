"""Tests of the orchard_hand package: numpy shapes and identities, agreement with the CLI's
--json output, errors, the batch (determinism, shards, resume) and the Ray driver."""

import json
import math
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import orchard_hand as oh

REPO = Path(__file__).resolve().parents[3]
GRASPS = REPO / "examples" / "grasps"


def cli():
    """The orchard-hand binary: $ORCHARD_HAND_BIN (CI sets it) or the debug build."""
    path = os.environ.get("ORCHARD_HAND_BIN") or str(REPO / "target" / "debug" / "orchard-hand")
    if not os.path.exists(path):
        if os.environ.get("ORCHARD_HAND_BIN"):
            pytest.fail(f"ORCHARD_HAND_BIN={path} does not exist")
        pytest.skip("no orchard-hand binary built")
    return path


def test_builtin_hand_has_fourteen_dofs_and_named_joints():
    m = oh.builtin_hand()
    assert m.nq == len(m.joint_names) >= 14
    assert len(set(m.link_names)) == len(m.link_names)


def test_fk_poses_are_rigid_transforms_and_the_root_is_the_identity():
    m = oh.builtin_hand()
    q = np.linspace(0.0, 0.3, m.nq)
    poses = m.fk(q)
    assert set(poses) == set(m.link_names)
    for T in poses.values():
        assert T.shape == (4, 4)
        R = T[:3, :3]
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
        assert abs(np.linalg.det(R) - 1.0) < 1e-12
        np.testing.assert_array_equal(T[3], [0, 0, 0, 1])
    np.testing.assert_allclose(poses[m.link_names[0]], np.eye(4), atol=1e-15)


def test_jacobian_matches_finite_differences_of_fk():
    m = oh.builtin_hand()
    q = np.full(m.nq, 0.2)
    link = m.link_names[-1]
    point = np.array([0.01, 0.002, -0.001])
    J = m.jacobian(q, link, point)
    assert J.shape == (6, m.nq)
    h = 1e-6
    for j in range(m.nq):
        dq = np.zeros(m.nq)
        dq[j] = h
        Tp, Tm = m.fk(q + dq)[link], m.fk(q - dq)[link]
        pp = Tp[:3, :3] @ point + Tp[:3, 3]
        pm = Tm[:3, :3] @ point + Tm[:3, 3]
        np.testing.assert_allclose(J[:3, j], (pp - pm) / (2 * h), atol=1e-7)


def test_fk_batch_stacks_single_fk():
    m = oh.builtin_hand()
    qs = np.random.default_rng(0).uniform(0, 0.5, size=(3, m.nq))
    b = m.fk_batch(qs)
    for i in range(3):
        np.testing.assert_array_equal(b[m.link_names[-1]][i], m.fk(qs[i])[m.link_names[-1]])


def test_bad_input_raises_input_error_naming_the_field():
    m = oh.builtin_hand()
    with pytest.raises(oh.InputError, match="^q:"):
        m.fk([0.0])
    with pytest.raises(oh.InputError, match="link"):
        m.jacobian(np.zeros(m.nq), "no_such_link")
    with pytest.raises(oh.InputError):
        oh.load_model("no_such_file.toml")
    with pytest.raises(ValueError):
        oh.analyze_grasp({"object": {}})
    with pytest.raises(oh.InputError, match="shard"):
        oh.batch_rows(gestures="two_finger_pinch", shard="3/2")


def test_analyze_grasp_equals_the_cli_json():
    path = GRASPS / "citrus_pinch_3f.json"
    from_file = oh.analyze_grasp(path)
    from_dict = oh.analyze_grasp(json.loads(path.read_text()))
    assert from_file == from_dict
    out = subprocess.run([cli(), "--json", "grasp", "analyze", str(path)], check=True,
                         capture_output=True, text=True).stdout
    assert from_file == json.loads(out)
    assert from_file["force_closure"] in (True, False, None)


def test_objects_and_gestures_equal_the_cli_json():
    assert oh.objects() == json.loads(subprocess.run(
        [cli(), "--json", "objects"], check=True, capture_output=True, text=True).stdout)
    g = oh.gestures()
    assert len(g) == 13
    assert g == json.loads(subprocess.run(
        [cli(), "--json", "gestures"], check=True, capture_output=True, text=True).stdout)


SMALL = dict(gestures=["two_finger_pinch", "three_finger_pinch"], poses=2, seed=4)


def untimed(rows):
    return [{k: v for k, v in r.items() if k != "elapsed_s"} for r in rows]


@pytest.fixture(scope="module")
def objects_file(tmp_path_factory):
    # Two objects of the built-in library (Table 2 groups a and b), as a file of their own.
    text = (REPO / "data" / "objects.toml").read_text()
    blocks = ["[[object]]" + b for b in text.split("[[object]]")[1:]]
    keep = [b for b in blocks if 'name = "cherry_tomato_26"' in b or 'name = "small_citrus_38"' in b]
    assert len(keep) == 2
    p = tmp_path_factory.mktemp("objects") / "objects.toml"
    p.write_text("\n".join(keep))
    return p


@pytest.fixture(scope="module")
def single(objects_file):
    return oh.batch_rows(objects=objects_file, **SMALL)


def test_batch_rows_are_deterministic_and_shards_merge_to_the_whole(objects_file, single):
    n_objects = len(oh.objects(objects_file))
    assert len(single) == n_objects * 2 * 2
    assert [r["cell"] for r in single] == list(range(len(single)))
    again = oh.batch_rows(objects=objects_file, **SMALL)
    assert untimed(again) == untimed(single)
    parts = [oh.batch_rows(objects=objects_file, shard=f"{i}/3", **SMALL) for i in range(3)]
    merged = sorted((r for p in parts for r in p), key=lambda r: r["cell"])
    assert untimed(merged) == untimed(single)
    for r in single:
        assert r["status"] in ("stable", "unreachable", "collision", "insufficient_contact",
                               "not_force_closure", "infeasible", "error")
        assert (r["reason"] is None) == (r["status"] == "stable")


def test_batch_file_is_resumable_and_equals_the_cli_batch(tmp_path, objects_file, single):
    out = tmp_path / "rows.jsonl"
    s1 = oh.batch(out, objects=objects_file, **SMALL)
    assert (s1["evaluated"], s1["skipped"]) == (len(single), 0)
    s2 = oh.batch(out, objects=objects_file, **SMALL)
    assert (s2["evaluated"], s2["skipped"]) == (0, len(single))
    assert untimed(oh.read_batch(out)) == untimed(single)
    for name in ("cli.csv", "cli.parquet"):
        cli_out = tmp_path / name
        subprocess.run([cli(), "batch", "--objects", str(objects_file), "--gestures",
                        ",".join(SMALL["gestures"]), "--poses", "2", "--seed", "4", "--out",
                        str(cli_out)], check=True, capture_output=True)
        assert untimed(oh.read_batch(cli_out)) == untimed(single)


def test_a_parquet_batch_reads_the_same_in_pyarrow(tmp_path, objects_file, single):
    pq = pytest.importorskip("pyarrow.parquet")
    out = tmp_path / "rows.parquet"
    oh.batch(out, objects=objects_file, **SMALL)
    table = pq.read_table(out)
    assert table.column_names == list(single[0].keys())
    assert str(table.schema.field("cell").type) == "int64"
    assert str(table.schema.field("reason").type) == "string"
    assert untimed(table.to_pylist()) == untimed(single)


def test_ray_batch_with_two_local_workers_equals_the_single_process_batch(
        tmp_path, objects_file, single):
    ray = pytest.importorskip("ray")
    from orchard_hand import ray_batch

    out = tmp_path / "ray.parquet"
    summary = ray_batch.run(str(out), objects=str(objects_file), shards=2, num_cpus=2, **SMALL)
    assert summary["rows"] == len(single)
    assert not ray.is_initialized()
    assert untimed(oh.read_batch(out)) == untimed(single)


def test_kapandji_equals_the_cli_json_and_scores_the_passed_levels():
    r = oh.kapandji()
    out = subprocess.run([cli(), "--json", "kapandji"], check=True, capture_output=True,
                         text=True).stdout
    assert r == json.loads(out)
    # The score is the highest level L such that levels 1..L all pass.
    passed = [lvl["pass"] for lvl in r["levels"]]
    expected = next((i for i, p in enumerate(passed) if not p), len(passed))
    assert r["score"] == expected


def test_workspace_volumes_equal_the_cli_json(tmp_path):
    v = oh.workspace_volumes(samples_per_finger=2000, resolution_m=0.004)
    out = subprocess.run([cli(), "--json", "workspace", "--samples", "2000", "--resolution-mm", "4",
                          "--out", str(tmp_path)], check=True, capture_output=True, text=True).stdout
    assert v == json.loads(out)["volumes"]
    with pytest.raises(oh.InputError, match="samples_per_finger"):
        oh.workspace_volumes(samples_per_finger=0)


def test_an_exported_mjcf_hand_loads_with_the_same_fk(tmp_path):
    path = tmp_path / "hand.xml"
    subprocess.run([cli(), "export", "mjcf", "--out", str(path)], check=True, capture_output=True)
    a, b = oh.builtin_hand(), oh.load_model(path)
    assert b.nq == a.nq and b.joint_names == a.joint_names
    q = np.linspace(-0.1, 0.4, a.nq)
    pa, pb = a.fk(q), b.fk(q)
    for link, T in pa.items():
        if link in pb:
            np.testing.assert_allclose(pb[link][:3, 3], T[:3, 3], atol=1e-9)


def cli_json(*args):
    """The CLI's --json output of a command, parsed."""
    out = subprocess.run([cli(), "--json", *map(str, args)], check=True, capture_output=True,
                         text=True).stdout
    return json.loads(out)


def assert_same(a, b, path="", rtol=1e-12):
    """a == b, numbers to a relative tolerance (the extension is a release build, the CLI a
    test build)."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and list(a) == list(b), f"{path}: keys {list(a)} vs {b}"
        for k in a:
            assert_same(a[k], b[k], f"{path}.{k}", rtol)
    elif isinstance(a, (list, tuple, np.ndarray)):
        a, b = list(a), list(b)
        assert len(a) == len(b), f"{path}: lengths {len(a)} vs {len(b)}"
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, f"{path}[{i}]", rtol)
    elif isinstance(a, float) or isinstance(b, float):
        assert isinstance(a, (int, float)) and isinstance(b, (int, float)), f"{path}: {a} vs {b}"
        assert math.isclose(a, b, rel_tol=rtol, abs_tol=1e-300), f"{path}: {a} vs {b}"
    else:
        assert a == b, f"{path}: {a!r} vs {b!r}"


def index_target():
    """The index tip's position in H (m) at a flexed configuration, from fk."""
    m = oh.builtin_hand()
    q = np.zeros(m.nq)
    for name, x in {"index_mcp": 0.6, "index_pip": 0.5, "index_dip": 0.3}.items():
        q[m.joint_names.index(name)] = x
    return m, m.fk(q)["index_tip"][:3, 3]


def test_ik_equals_the_cli_json(tmp_path):
    m, target = index_target()
    r = m.ik({"index": target})
    targets = tmp_path / "targets.json"
    targets.write_text(json.dumps([{"finger": "index", "target": target.tolist()}]))
    c = cli_json("ik", "--targets", targets)
    mine = {k: v for k, v in r.items() if k not in ("q", "u")}
    assert_same(mine, c)
    assert r["status"] == "converged"


def test_ik_fk_of_the_returned_q_reaches_the_target_within_the_tolerance():
    m, target = index_target()
    for tol in (1e-7, 1e-4):
        r = m.ik([("index", target)], tolerance_m=tol)
        assert r["status"] == "converged"
        reached = m.fk(r["q"])["index_tip"][:3, 3]
        assert np.linalg.norm(reached - target) <= tol
        np.testing.assert_allclose(r["tasks"][0]["reached"], reached, atol=1e-12)


def test_ik_far_target_is_an_unreachable_status_with_the_fk_distance_as_residual():
    m = oh.builtin_hand()
    target = np.array([0.4, 0.0, 0.0])
    r = m.ik({"middle": target})
    assert set(r["status"]) == {"unreachable"}
    tip = m.fk(r["q"])["middle_tip"][:3, 3]
    assert math.isclose(r["residual"], np.linalg.norm(target - tip), rel_tol=1e-9)
    assert math.isclose(r["status"]["unreachable"]["residual"], r["residual"], rel_tol=1e-12)


def test_ik_bad_input_raises_input_error_naming_the_field():
    m = oh.builtin_hand()
    with pytest.raises(oh.InputError, match=r"^targets\[0\]\.finger: unknown finger 'pinky'"):
        m.ik({"pinky": [0.1, 0.0, 0.0]})
    with pytest.raises(oh.InputError, match="^tolerance_m"):
        m.ik({"index": [0.1, 0.0, 0.0]}, tolerance_m=-1.0)
    with pytest.raises(oh.InputError, match="^starts"):
        m.ik({"index": [0.1, 0.0, 0.0]}, starts=5000)
    with pytest.raises(oh.InputError, match="^starts: must be >= 0, got -1"):
        m.ik({"index": [0.1, 0.0, 0.0]}, starts=-1)
    with pytest.raises(oh.InputError, match=r"^targets\[1\]\.target"):
        m.ik([("index", [0.1, 0.0, 0.0]), ("thumb", [1e300, 0.0, 0.0])])
    with pytest.raises(oh.InputError, match="^seed"):
        m.ik({"index": [0.1, 0.0, 0.0]}, seed=[0.0])


def test_hertz_equals_the_cli_json():
    assert_same(oh.hertz(2.0), cli_json("hertz", "--force-n", "2"))
    py = oh.hertz(1.5, r1_m=0.012, r2_m=math.inf, e1_pa=2e11, nu1=0.3, e2_pa=5e6, nu2=0.45,
                  mu=0.2, allowable_pressure_pa=3e5)
    c = cli_json("hertz", "--force-n", "1.5", "--r1-mm", "12", "--r2-mm", "inf", "--e1-mpa",
                 "200000", "--nu1", "0.3", "--e2-mpa", "5", "--nu2", "0.45", "--mu", "0.2",
                 "--allowable-mpa", "0.3")
    assert_same(py, c, rtol=1e-9)  # the CLI converts mm and MPa
    assert py["mu_source"] == "option" and py["body2"]["material"] is None


def test_hertz_patch_follows_the_closed_form():
    F = 2.0
    h = oh.hertz(F)
    b1, b2, p = h["body1"], h["body2"], h["patch"]
    # eq. (13): 1/E* = (1 - nu1²)/E1 + (1 - nu2²)/E2; eq. (12): 1/R = 1/R1 + 1/R2.
    e_star = 1.0 / ((1 - b1["poisson_ratio"] ** 2) / b1["youngs_modulus_pa"]
                    + (1 - b2["poisson_ratio"] ** 2) / b2["youngs_modulus_pa"])
    R = 1.0 / (1.0 / b1["radius_m"] + 1.0 / b2["radius_m"])
    # Paper section 4.3: pad 10 mm, navel orange 79 mm (Table 3) at its larger radius.
    assert math.isclose(b1["radius_m"], 0.010) and math.isclose(b2["radius_m"], 0.0395)
    a = (3 * F * R / (4 * e_star)) ** (1 / 3)  # eq. (14)
    assert math.isclose(p["contact_radius_m"], a, rel_tol=1e-9)
    assert math.isclose(p["indentation_m"], a * a / R, rel_tol=1e-9)
    assert math.isclose(p["peak_pressure_pa"], 3 * F / (2 * math.pi * a * a), rel_tol=1e-9)
    # F = (4/3) E* R^(1/2) d^(3/2): eight times the force, four times the indentation.
    h8 = oh.hertz(8 * F)
    assert math.isclose(h8["patch"]["indentation_m"], 4 * p["indentation_m"], rel_tol=1e-9)
    # Full-slip torsion (3 pi / 16) mu a F.
    assert math.isclose(h["torsional_friction_limit_nm"],
                        3 * math.pi / 16 * h["mu"] * a * F, rel_tol=1e-9)


def test_hertz_bad_input_raises_input_error_naming_the_field():
    with pytest.raises(oh.InputError, match="^force_n"):
        oh.hertz(-1.0)
    with pytest.raises(oh.InputError, match="^body2.material: .*unobtainium"):
        oh.hertz(1.0, material2="unobtainium")
    with pytest.raises(oh.InputError, match="^body1.radius_m"):
        oh.hertz(1.0, r1_m=0.0)
    with pytest.raises(oh.InputError, match="^body1.elastic: .*poisson_ratio"):
        oh.hertz(1.0, e1_pa=1e9, nu1=0.7)
    with pytest.raises(oh.InputError, match="^e2_pa/nu2"):
        oh.hertz(1.0, e2_pa=1e9)
    with pytest.raises(oh.InputError, match="^mu"):
        oh.hertz(1.0, mu=-0.1)


def untimed_report(r):
    """The experiments report without the wall-clock times (any `elapsed_s`, the top-level
    `timings_s`) and the list of files written."""
    if isinstance(r, dict):
        return {k: untimed_report(v) for k, v in r.items()
                if k not in ("elapsed_s", "timings_s", "files")}
    if isinstance(r, list):
        return [untimed_report(v) for v in r]
    return r


@pytest.fixture(scope="module")
def quick_experiments():
    return oh.experiments(quick=True, trials=2, seed=3)


def test_quick_experiments_equal_the_cli_json(tmp_path, quick_experiments):
    c = cli_json("experiments", "--quick", "--trials", "2", "--seed", "3", "--out", tmp_path)
    assert_same(untimed_report(quick_experiments), untimed_report(c), rtol=1e-9)
    assert quick_experiments["files"] == []  # no out_dir: nothing written


def test_quick_experiments_report_every_section_and_agree_with_the_single_bindings(
        quick_experiments):
    r = quick_experiments
    assert {"kapandji", "workspace", "table2", "table3", "range", "control"} <= set(r)
    assert (r["seed"], r["trials"]) == (3, 2)
    assert r["kapandji"] == oh.kapandji()
    # ExperimentOptions::quick samples 5000 Halton points per finger at 4 mm.
    assert r["workspace"]["samples_per_finger"] == 5000
    assert r["workspace"]["volumes"] == oh.workspace_volumes(samples_per_finger=5000,
                                                             resolution_m=0.004)
    t2 = r["table2"]
    assert t2["agreements"] == sum(g["agrees_with_paper"] for g in t2["groups"])


def test_experiments_bad_input_raises_input_error_naming_the_field():
    with pytest.raises(oh.InputError, match="^trials"):
        oh.experiments(quick=True, trials=0)
