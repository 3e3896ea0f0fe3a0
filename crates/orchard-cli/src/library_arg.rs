//! The gesture and object libraries of the commands that take `--gestures FILE` and
//! `--object-file FILE`: the built-in data without the flag, the file's entries with it (a file
//! that cannot be read or parsed is bad input, exit 2).

use std::path::Path;

use orchard_object::Object;
use orchard_planning::gesture::GestureLibrary;

use crate::error::BadInputExt;

/// `--gestures`: the file's gesture library, or the built-in `data/gestures.toml`.
pub fn gesture_library(file: Option<&Path>) -> anyhow::Result<GestureLibrary> {
    match file {
        None => Ok(GestureLibrary::builtin()),
        Some(p) => GestureLibrary::load(p).bad_input(),
    }
}

/// `--object-file`: the file's objects, or the built-in `data/objects.toml`.
pub fn object_library(file: Option<&Path>) -> anyhow::Result<Vec<Object>> {
    match file {
        None => Ok(orchard_object::builtin_objects()),
        Some(p) => orchard_object::load_objects(p).bad_input(),
    }
}
