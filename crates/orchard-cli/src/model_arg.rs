//! The `--model FILE` option shared by the commands that need a hand model.

use std::path::PathBuf;

use orchard_model::HandModel;

use crate::error::BadInputExt;

/// Which hand model to use.
#[derive(Debug, Clone, clap::Args)]
pub struct ModelArgs {
    /// Hand model file (.toml, .urdf, or MJCF .xml/.mjcf); default: the built-in orchard hand.
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
}

impl ModelArgs {
    /// Loads the model. A file that cannot be read or is invalid is bad input (exit code 2).
    pub fn load(&self) -> anyhow::Result<HandModel> {
        match &self.model {
            None => Ok(orchard_model::builtin::orchard_hand()),
            Some(path) => orchard_model::load_model(path).bad_input(),
        }
    }

    /// Loads the model and reports the number of load warnings on stderr (the `model` command
    /// lists them).
    pub fn load_quietly(&self) -> anyhow::Result<HandModel> {
        let model = self.load()?;
        if !model.warnings().is_empty() {
            eprintln!(
                "note: model '{}' has {} load warning(s); `orchard-hand model` lists them",
                model.name(),
                model.warnings().len()
            );
        }
        Ok(model)
    }
}
