//! `orchard-hand batch`: a grid of objects x gestures x sampled placements evaluated in
//! parallel into a CSV, JSON-lines or Parquet file, resumable (`orchard_planning::batch::run_batch`);
//! this module parses the flags, shows the progress bar and renders the summary.

use std::path::PathBuf;

use orchard_planning::batch::{gesture_names, run_batch, BatchSpec, Shard};
use orchard_planning::gesture::GestureLibrary;
use orchard_planning::plan::PlanOptions;

use crate::error::bad_input;
use crate::model_arg::ModelArgs;
use crate::output::{fmt, print_json, print_text, OutputMode};
use crate::progress::progress_bar;

#[derive(Debug, clap::Args)]
pub struct BatchArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Object file (default: the built-in objects, `data/objects.toml`).
    #[arg(long, value_name = "FILE")]
    pub objects: Option<PathBuf>,
    /// `all`, or a comma-separated list of gesture names.
    #[arg(long, value_name = "all|LIST", default_value = "all")]
    pub gestures: String,
    /// Placements per object and gesture (the first is the nominal one).
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub poses: usize,
    /// This process's share of the grid, `i/n` (cells whose index is i modulo n).
    #[arg(long, value_name = "i/n", default_value = "0/1")]
    pub shard: String,
    /// Seed of the placement sampling.
    #[arg(long, value_name = "S", default_value_t = 0)]
    pub seed: u64,
    /// Output file: `.csv`, `.jsonl` or `.parquet`; rows already there are skipped.
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
}

pub fn run(args: &BatchArgs, out: OutputMode) -> anyhow::Result<()> {
    let model = args.model.load()?;
    let library = GestureLibrary::builtin();
    let objects = match &args.objects {
        Some(p) => orchard_object::load_objects(p).map_err(bad_input)?,
        None => orchard_object::builtin_objects(),
    };
    let names: Vec<String> = args
        .gestures
        .split(',')
        .map(|s| s.trim().to_string())
        .collect();
    let spec = BatchSpec {
        objects,
        gestures: gesture_names(&library, &names).map_err(bad_input)?,
        poses: args.poses,
        seed: args.seed,
        shard: Shard::parse(&args.shard).map_err(bad_input)?,
        options: PlanOptions::default(),
    };
    let bar = progress_bar(0, "batch", out.json);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{msg:>8} [{bar:40}] {pos}/{len} {per_sec} ETA {eta}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    let summary = run_batch(&model, &library, &spec, &args.out, |done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    })
    .map_err(bad_input)?;
    bar.finish_and_clear();
    if out.json {
        return print_json(&summary);
    }
    print_text(&format!(
        "{}: {} cells, {} already there, {} evaluated ({} stable) in {} s, {} per s\n",
        summary.out.display(),
        summary.cells,
        summary.skipped,
        summary.evaluated,
        summary.stable,
        fmt(summary.elapsed_s, 2),
        fmt(summary.rate_per_s, 1),
    ))
}
