//! `orchard-hand view`: the 3-D viewer (`orchard_viewer`). Builds the page of the hand at rest,
//! at a joint configuration, or holding a planned grasp, and writes it (`--out FILE.html`),
//! prints its scene (`--json`), or serves it on the loopback interface.

use std::path::PathBuf;

use orchard_kinematics::workspace::{Sampling, WorkspaceOptions};
use orchard_planning::plan::PlanOptions;
use orchard_viewer::{page_html, view_scene, Server, ViewContent, ViewRequest, ViewerError};

use crate::error::{bad_input, BadInputExt};
use crate::joint_config::read_joint_config;
use crate::library_arg::{gesture_library, object_library};
use crate::model_arg::ModelArgs;
use crate::output::{print_json, OutputMode};

#[derive(Debug, clap::Args)]
pub struct ViewArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Plan this gesture (`orchard-hand gestures` lists them) on `--object` and show the grasp.
    #[arg(
        long,
        value_name = "NAME",
        requires = "object",
        conflicts_with = "config"
    )]
    pub gesture: Option<String>,
    /// The object of `--gesture`, by name in the object library (or in `--object-file`).
    #[arg(long, value_name = "NAME", requires = "gesture")]
    pub object: Option<String>,
    /// An object file (TOML, `[[object]]` entries) to look `--object` up in.
    #[arg(long, value_name = "FILE", requires = "gesture")]
    pub object_file: Option<PathBuf>,
    /// A gesture file instead of the built-in `data/gestures.toml`.
    #[arg(long, value_name = "FILE", requires = "gesture")]
    pub gestures: Option<PathBuf>,
    /// JSON object mapping joint names to positions in rad (others 0): show the hand there.
    #[arg(long, value_name = "FILE.json")]
    pub config: Option<PathBuf>,
    /// Also show the fingertip workspaces, N Halton samples per finger.
    #[arg(long, value_name = "N")]
    pub workspace: Option<u64>,
    /// Port of the loopback server (127.0.0.1) [default: 8765; 0 picks a free one].
    #[arg(long, value_name = "P", conflicts_with = "out")]
    pub port: Option<u16>,
    /// Write the self-contained page to this file instead of serving it.
    #[arg(long, value_name = "FILE.html")]
    pub out: Option<PathBuf>,
}

/// Port when `--port` is not given.
const DEFAULT_PORT: u16 = 8765;

fn request(args: &ViewArgs, model: &orchard_model::HandModel) -> anyhow::Result<ViewRequest> {
    let content = match (&args.gesture, &args.config) {
        (Some(gesture), _) => {
            let library = gesture_library(args.gestures.as_deref())?;
            let objects = object_library(args.object_file.as_deref())?;
            let name = args
                .object
                .as_deref()
                .ok_or_else(|| bad_input("--gesture needs --object NAME"))?;
            let object = orchard_object::find_object(&objects, name).bad_input()?;
            ViewContent::Gesture {
                library: Box::new(library),
                gesture: gesture.clone(),
                object: Box::new(object.clone()),
                options: Box::new(PlanOptions::default()),
            }
        }
        (None, Some(path)) => ViewContent::Joints(read_joint_config(model, path)?),
        (None, None) => ViewContent::Rest,
    };
    let workspace = args.workspace.map(|n| WorkspaceOptions {
        sampling: Sampling::Halton {
            samples_per_finger: n,
        },
        fingers: None,
    });
    Ok(ViewRequest { content, workspace })
}

pub fn run(args: &ViewArgs, out: OutputMode) -> anyhow::Result<()> {
    let model = args.model.load_quietly()?;
    let scene = view_scene(&model, &request(args, &model)?).map_err(|e| match e {
        ViewerError::Json(_) | ViewerError::Io(_) => anyhow::Error::new(e),
        other => bad_input(other),
    })?;
    if out.json {
        return print_json(&scene);
    }
    let page = page_html(&scene).bad_input()?;
    if let Some(path) = &args.out {
        std::fs::write(path, page).bad_input_in(format!("{}: cannot write", path.display()))?;
        eprintln!("wrote {} ({})", path.display(), scene.title);
        return Ok(());
    }
    let port = args.port.unwrap_or(DEFAULT_PORT);
    let server = Server::bind(port, page, serde_json::to_string(&scene)?)
        .bad_input_in(format!("--port {port}: cannot listen on 127.0.0.1"))?;
    eprintln!(
        "serving {} at {} (loopback only; Ctrl-C stops)",
        scene.title,
        server.url()?
    );
    server.serve_forever()?;
    Ok(())
}
