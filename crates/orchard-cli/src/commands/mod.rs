//! The subcommands, one module each, and the top-level argument parser.

use clap::{CommandFactory, Parser, Subcommand};

use crate::output::OutputMode;

pub mod batch;
pub mod demo;
pub mod experiments;
pub mod export;
pub mod fk;
pub mod gestures;
pub mod grasp;
pub mod grasp_pinch;
pub mod grasp_plan;
pub mod hertz;
pub mod ik;
pub mod kapandji;
pub mod model;
pub mod objects;
pub mod view;
pub mod workspace;

/// Grasp analysis for the orchard dexterous hand (and other hands given as TOML or URDF).
///
/// Units are SI in files and JSON output (m, rad, N, Pa); text output uses mm, deg and MPa.
#[derive(Debug, Parser)]
#[command(name = "orchard-hand", version)]
pub struct Cli {
    /// Print machine-readable JSON on stdout (SI units, unit-suffixed names where not SI).
    #[arg(long, global = true)]
    pub json: bool,
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Summary of a hand model: fingers, joints, actuators, couplings (warnings on stderr).
    Model(model::SummaryArgs),
    /// Forward kinematics: the pose of every link in the hand frame H for a joint configuration.
    Fk(fk::FkArgs),
    /// Numerical inverse kinematics of one or more fingertips to targets in H.
    Ik(ik::IkArgs),
    /// Fingertip workspaces: point clouds (CSV, PLY), figures (SVG, PNG) and volumes.
    Workspace(workspace::WorkspaceArgs),
    /// The Kapandji opposition test of the thumb: score and per-level results.
    Kapandji(kapandji::KapandjiArgs),
    /// The main job: the paper's experiments in simulation (Kapandji, workspace, Tables 2 and 3,
    /// graspable range, joint control) in one report (Markdown, HTML, figures, results.json).
    Experiments(experiments::ExperimentsArgs),
    /// A tour on built-in defaults: model summary, Kapandji score, workspace figure, grasp.
    Demo(demo::DemoArgs),
    /// One Hertz contact: patch size, pressures, stiffnesses, torsional limit, bruise check.
    Hertz(hertz::HertzArgs),
    /// Grasp analysis of contacts on an object.
    Grasp(grasp::GraspArgs),
    /// The grasped objects (built-in library or --objects FILE): shape, size, mass properties.
    Objects(objects::ObjectsArgs),
    /// The orchard gestures (13, paper Figure 1 reconstructed) and the Table 2 groups.
    Gestures(gestures::GesturesArgs),
    /// The 3-D viewer: the hand (at rest, at --config, or holding --gesture on --object) in a
    /// self-contained web page, served on 127.0.0.1 or written with --out FILE.html.
    View(view::ViewArgs),
    /// A hand model as URDF or MJCF, or a MuJoCo scene of a planned grasp (--gesture, --object).
    Export(export::ExportArgs),
    /// Batch evaluation: objects x gestures x sampled placements, in parallel, into CSV or
    /// JSON lines (resumable; `--shard i/n` for one share of the grid).
    Batch(batch::BatchArgs),
}

/// The command-line parser: [`Cli`] with every option that takes a value accepting a negative
/// number (`--r1-mm -10` is the value -10, which the command then rejects by range with a named
/// message, instead of clap's "unexpected argument '-1'"), in every subcommand.
pub fn command() -> clap::Command {
    negative_numbers_as_values(Cli::command())
}

fn negative_numbers_as_values(cmd: clap::Command) -> clap::Command {
    cmd.mut_args(|a| {
        if a.get_action().takes_values() {
            a.allow_negative_numbers(true)
        } else {
            a
        }
    })
    .mut_subcommands(negative_numbers_as_values)
}

/// Runs the parsed command line.
pub fn run(cli: &Cli) -> anyhow::Result<()> {
    let out = OutputMode { json: cli.json };
    match &cli.command {
        Command::Model(a) => model::run(a, out),
        Command::Fk(a) => fk::run(a, out),
        Command::Ik(a) => ik::run(a, out),
        Command::Workspace(a) => workspace::run(a, out),
        Command::Kapandji(a) => kapandji::run(a, out),
        Command::Experiments(a) => experiments::run(a, out),
        Command::Demo(a) => demo::run(a, out),
        Command::Hertz(a) => hertz::run(a, out),
        Command::Grasp(a) => grasp::run(a, out),
        Command::Objects(a) => objects::run(a, out),
        Command::Gestures(a) => gestures::run(a, out),
        Command::View(a) => view::run(a, out),
        Command::Export(a) => export::run(a, out),
        Command::Batch(a) => batch::run(a, out),
    }
}
