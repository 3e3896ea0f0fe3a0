//! Batch evaluation: the grid, shards, determinism, the single-placement cell against the
//! planner called directly, the output formats and resuming.

use std::path::PathBuf;

use orchard_geometry::GeometryModel;
use orchard_model::builtin::orchard_hand;
use orchard_object::{builtin_objects, find_object, Object};
use orchard_planning::batch::{
    batch_cells, batch_rows, existing_keys, gesture_names, parquet, read_batch_rows, run_batch,
    write_batch_rows, BatchFormat, BatchRow, BatchSpec, Shard,
};
use orchard_planning::gesture::GestureLibrary;
use orchard_planning::gesture_plan::plan_target;
use orchard_planning::plan::{plan_grasp, PlanOptions};

fn objects(names: &[&str]) -> Vec<Object> {
    let all = builtin_objects();
    names
        .iter()
        .map(|n| find_object(&all, n).unwrap().clone())
        .collect()
}

fn spec(poses: usize, seed: u64, shard: Shard) -> BatchSpec {
    BatchSpec {
        objects: objects(&["cherry_tomato_26", "branch_8"]),
        gestures: vec!["two_finger_pinch".into(), "three_finger_pinch".into()],
        poses,
        seed,
        shard,
        options: PlanOptions::default(),
    }
}

fn untimed(rows: &[BatchRow]) -> Vec<BatchRow> {
    rows.iter().map(BatchRow::without_timing).collect()
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("orchard-batch-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    let _ = std::fs::remove_file(&p);
    p
}

#[test]
fn shards_partition_the_grid_in_cell_order() {
    let whole = batch_cells(&spec(3, 7, Shard::ALL)).unwrap();
    assert_eq!(whole.len(), 2 * 2 * 3);
    assert!(whole.iter().enumerate().all(|(i, c)| c.cell == i));
    let mut merged: Vec<_> = (0..3)
        .flat_map(|i| batch_cells(&spec(3, 7, Shard::new(i, 3).unwrap())).unwrap())
        .collect();
    merged.sort_by_key(|c| c.cell);
    assert_eq!(merged, whole);
}

#[test]
fn pose_zero_is_nominal_and_sampled_poses_stay_in_range_with_no_turn_of_a_sphere() {
    let s = spec(5, 3, Shard::ALL);
    let r = s.options.offset_range_m;
    let a = s.options.rotation_range_rad;
    for c in batch_cells(&s).unwrap() {
        let o = c.offset_h;
        if c.pose == 0 {
            assert_eq!(o.norm(), 0.0);
            continue;
        }
        assert!(o.rows(0, 3).iter().all(|x| x.abs() <= r));
        assert!(o.rows(0, 3).norm() > 0.0);
        if c.object == 0 {
            // the cherry tomato is a sphere: no rotation
            assert_eq!(o.rows(3, 3).norm(), 0.0);
        } else {
            assert!(o.rows(3, 3).iter().all(|x| x.abs() <= a));
            assert!(o.rows(3, 3).norm() > 0.0);
        }
    }
}

#[test]
fn the_same_seed_gives_the_same_cells_and_another_seed_other_poses() {
    let a = batch_cells(&spec(4, 11, Shard::ALL)).unwrap();
    let b = batch_cells(&spec(4, 11, Shard::ALL)).unwrap();
    let c = batch_cells(&spec(4, 12, Shard::ALL)).unwrap();
    assert_eq!(a, b);
    assert!(a.iter().zip(&c).any(|(x, y)| x.offset_h != y.offset_h));
}

#[test]
fn merged_shards_equal_the_single_batch_row_for_row_and_pose_zero_is_the_planner_without_search() {
    let model = orchard_hand();
    let library = GestureLibrary::builtin();
    let mut s = spec(2, 5, Shard::ALL);
    s.objects.truncate(1);
    let whole = batch_rows(&model, &library, &s).unwrap();
    assert_eq!(whole.len(), 4);
    let mut merged = Vec::new();
    for i in 0..2 {
        s.shard = Shard::new(i, 2).unwrap();
        merged.extend(batch_rows(&model, &library, &s).unwrap());
    }
    merged.sort_by_key(|r| r.cell);
    assert_eq!(untimed(&merged), untimed(&whole));

    // Independent path: the planner itself at the nominal placement with the search off (and
    // its full analysis, of which a row reports a part).
    let geometry = GeometryModel::from_hand(&model).unwrap();
    let mut options = PlanOptions::default();
    options.search.samples = 0;
    options.search.refine_rounds = 0;
    options.search.seed = 5;
    for row in whole.iter().filter(|r| r.pose == 0) {
        let g = library
            .gesture(&row.gesture)
            .unwrap()
            .validate_for(&model)
            .unwrap();
        let target = plan_target(&g, &s.objects[0]).unwrap();
        let plan = plan_grasp(&model, &geometry, &target, &s.objects[0], &options).unwrap();
        assert_eq!(row.status, plan.status.name());
        assert_eq!(row.force_closure, plan.force_closure);
        // The batch computes epsilon_L1 alone (no hull for the volume or the L-infinity
        // epsilon), the planner's report with the full hull: the same facet, to round-off.
        match (row.epsilon_l1, plan.epsilon_l1) {
            (Some(a), Some(b)) => assert!((a - b).abs() <= 1e-12 * b.abs().max(1e-3), "{a} {b}"),
            (a, b) => assert_eq!(a, b),
        }
        assert_eq!(row.dynamic_margin, plan.dynamic_margin);
        assert_eq!(row.contacts, plan.contacts.len());
        assert_eq!(row.reason.is_some(), !plan.status.is_stable());
        let total: f64 = plan.contacts.iter().filter_map(|c| c.normal_force).sum();
        if let Some(t) = row.total_normal_force {
            assert!((t - total).abs() <= 1e-12 * total.max(1.0));
            assert!(row.max_normal_force.unwrap() <= t);
        }
    }
}

#[test]
fn a_rerun_skips_the_rows_already_written_and_completes_a_cut_off_file() {
    let model = orchard_hand();
    let library = GestureLibrary::builtin();
    let mut s = spec(2, 1, Shard::ALL);
    s.objects.truncate(1);
    s.gestures.truncate(1);
    for name in ["rows.csv", "rows.jsonl"] {
        let out = temp(name);
        let first = run_batch(&model, &library, &s, &out, |_, _| {}).unwrap();
        assert_eq!((first.cells, first.skipped, first.evaluated), (2, 0, 2));
        let rows = read_batch_rows(&out).unwrap();
        assert_eq!(
            untimed(&rows),
            untimed(&batch_rows(&model, &library, &s).unwrap())
        );
        let again = run_batch(&model, &library, &s, &out, |_, _| {}).unwrap();
        assert_eq!((again.skipped, again.evaluated), (2, 0));
        assert_eq!(read_batch_rows(&out).unwrap(), rows);
        // Cut the file in the middle of its last row: that row is evaluated again.
        let text = std::fs::read_to_string(&out).unwrap();
        let last_start = text[..text.len() - 1].rfind('\n').unwrap() + 1;
        std::fs::write(&out, &text[..last_start + 5]).unwrap();
        let fmt = BatchFormat::from_path(&out).unwrap();
        assert_eq!(existing_keys(&out, fmt).unwrap().len(), 1);
        let resumed = run_batch(&model, &library, &s, &out, |_, _| {}).unwrap();
        assert_eq!((resumed.skipped, resumed.evaluated), (1, 1));
        assert_eq!(untimed(&read_batch_rows(&out).unwrap()), untimed(&rows));
    }
}

#[test]
fn rows_written_as_csv_json_lines_or_parquet_read_back_unchanged() {
    let row = BatchRow {
        cell: 3,
        object: "a, \"quoted\" name".into(),
        gesture: "g".into(),
        pose: 2,
        offset_x_m: 1.0e-3 / 3.0,
        offset_y_m: -2.5e-4,
        offset_z_m: 0.0,
        rotation_x_rad: 0.1,
        rotation_y_rad: -0.2,
        rotation_z_rad: 1e-300,
        status: "infeasible".into(),
        reason: Some("infeasible: friction, cone \"c1\"".into()),
        contacts: 4,
        force_closure: Some(false),
        closure_margin: None,
        epsilon_l1: Some(0.123456789012345),
        dynamic_margin: Some(-0.5),
        total_normal_force: Some(2.0),
        max_normal_force: Some(1.0),
        peak_pressure: Some(1.5e5),
        elapsed_s: 0.01,
    };
    let other = BatchRow {
        reason: None,
        force_closure: None,
        status: "stable".into(),
        ..row.clone()
    };
    for name in ["w.csv", "w.jsonl", "w.parquet"] {
        let p = temp(name);
        write_batch_rows(&p, &[row.clone(), other.clone()]).unwrap();
        assert_eq!(
            read_batch_rows(&p).unwrap(),
            vec![row.clone(), other.clone()]
        );
    }
}

#[test]
fn bad_shards_gestures_and_formats_are_errors_that_name_the_field() {
    for bad in ["2/2", "1", "a/b", "0/0", "-1/2"] {
        let e = Shard::parse(bad).unwrap_err().to_string();
        assert!(e.starts_with("shard:"), "{e}");
    }
    let library = GestureLibrary::builtin();
    let e = gesture_names(&library, &["no_such_gesture".into()])
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("gestures:"), "{e}");
    assert_eq!(gesture_names(&library, &["all".into()]).unwrap().len(), 13);
    let e = BatchFormat::from_path(std::path::Path::new("x.xlsx"))
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("out:"), "{e}");
    let mut s = spec(0, 0, Shard::ALL);
    assert!(batch_cells(&s)
        .unwrap_err()
        .to_string()
        .starts_with("poses:"));
    s.poses = 1;
    s.gestures.clear();
    assert!(batch_cells(&s)
        .unwrap_err()
        .to_string()
        .starts_with("gestures:"));
}

#[test]
fn a_parquet_rerun_skips_the_rows_of_the_file_and_of_an_interrupted_runs_journal() {
    let model = orchard_hand();
    let library = GestureLibrary::builtin();
    let mut one = spec(1, 1, Shard::ALL);
    one.objects.truncate(1);
    one.gestures.truncate(1);
    let three = BatchSpec {
        poses: 3,
        ..one.clone()
    };
    let all = batch_rows(&model, &library, &three).unwrap();
    let out = temp("resume.parquet");
    let journal = parquet::journal_path(&out);
    let _ = std::fs::remove_file(&journal);
    let first = run_batch(&model, &library, &one, &out, |_, _| {}).unwrap();
    assert_eq!((first.cells, first.evaluated), (1, 1));
    assert!(!journal.exists(), "a finished run removes its journal");
    assert_eq!(untimed(&read_batch_rows(&out).unwrap()), untimed(&all[..1]));
    // An interrupted run of three poses: pose 1 finished, pose 2 cut off mid-line.
    let line = serde_json::to_string(&all[1]).unwrap();
    let cut = serde_json::to_string(&all[2]).unwrap();
    std::fs::write(&journal, format!("{line}\n{}", &cut[..20])).unwrap();
    assert_eq!(
        existing_keys(&out, BatchFormat::Parquet).unwrap().len(),
        2,
        "the file's row and the journal's complete line"
    );
    let resumed = run_batch(&model, &library, &three, &out, |_, _| {}).unwrap();
    assert_eq!((resumed.skipped, resumed.evaluated), (2, 1));
    assert!(!journal.exists());
    let rows = read_batch_rows(&out).unwrap();
    assert_eq!(untimed(&rows), untimed(&all), "cell order, every row once");
    // A file that is not Parquet is an error naming it, and the run writes nothing.
    let junk = temp("junk.parquet");
    std::fs::write(&junk, "not parquet").unwrap();
    let e = run_batch(&model, &library, &one, &junk, |_, _| {})
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("out:") && e.contains("junk.parquet"), "{e}");
    assert_eq!(std::fs::read_to_string(&junk).unwrap(), "not parquet");
}
