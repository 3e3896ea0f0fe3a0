//! `orchard-hand export urdf|mjcf`: a hand model as URDF or MJCF (`orchard_export`), or with
//! `--gesture G --object O` a MuJoCo scene of the planned grasp (`orchard_export::scene`).
//! Writes the file (`--out`) or prints it on stdout; warnings go to stderr; `--json` prints the
//! library's report (the text, the warnings and, for a scene, the plan) instead.

use std::path::PathBuf;

use orchard_export::mjcf::{to_mjcf, MjcfOptions};
use orchard_export::scene::{gesture_scene, SceneOptions};
use orchard_export::urdf::to_urdf;

use crate::error::{bad_input, BadInputExt};
use crate::library_arg::{gesture_library, object_library};
use crate::model_arg::ModelArgs;
use crate::output::{print_json, OutputMode};

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    Urdf,
    Mjcf,
}

#[derive(Debug, Clone, clap::Args)]
pub struct ExportArgs {
    /// Output format.
    #[arg(value_enum)]
    pub format: Format,
    #[command(flatten)]
    pub model: ModelArgs,
    /// Write to this file instead of stdout.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// A scene (MJCF only): plan this gesture on `--object` and write hand, object and grasp.
    #[arg(long, value_name = "NAME", requires = "object")]
    pub gesture: Option<String>,
    /// The object of the scene (a name of the object library).
    #[arg(long, value_name = "NAME", requires = "gesture")]
    pub object: Option<String>,
    /// An object file (TOML) to look `--object` up in instead of the built-in library.
    #[arg(long, value_name = "FILE")]
    pub object_file: Option<PathBuf>,
    /// A gesture file instead of the built-in `data/gestures.toml`.
    #[arg(long, value_name = "FILE")]
    pub gestures: Option<PathBuf>,
}

pub fn run(args: &ExportArgs, out: OutputMode) -> anyhow::Result<()> {
    let model = args.model.load_quietly()?;
    let report = match (&args.gesture, &args.object) {
        (Some(gesture), Some(object)) => {
            if args.format != Format::Mjcf {
                return Err(bad_input("--gesture/--object: scenes are MJCF only"));
            }
            let library = gesture_library(args.gestures.as_deref())?;
            let objects = object_library(args.object_file.as_deref())?;
            let object = orchard_object::find_object(&objects, object).bad_input()?;
            let scene = gesture_scene(&model, &library, gesture, object, &SceneOptions::default())
                .bad_input()?;
            eprintln!(
                "plan of {gesture} on {}: {}",
                object.name(),
                scene.plan.status.name()
            );
            if out.json {
                return write(args, &scene.mjcf.text, &scene.mjcf.warnings, || {
                    print_json(&scene)
                });
            }
            scene.mjcf
        }
        _ => match args.format {
            Format::Urdf => to_urdf(&model).bad_input()?,
            Format::Mjcf => to_mjcf(&model, &MjcfOptions::default()).bad_input()?,
        },
    };
    let json = out.json;
    write(args, &report.text, &report.warnings, || {
        if json {
            print_json(&report)
        } else {
            print!("{}", report.text);
            Ok(())
        }
    })
}

/// Warnings to stderr; the text to `--out`, else `stdout()`.
fn write(
    args: &ExportArgs,
    text: &str,
    warnings: &[String],
    stdout: impl FnOnce() -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    for w in warnings {
        eprintln!("warning: {w}");
    }
    match &args.out {
        Some(path) => {
            std::fs::write(path, text).bad_input_in(path.display().to_string())?;
            eprintln!("wrote {}", path.display());
            Ok(())
        }
        None => stdout(),
    }
}
