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
