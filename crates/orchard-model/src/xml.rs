//! XML reading shared by the URDF and MJCF importers.

use roxmltree::Document;

use crate::error::ModelError;

/// `text` as an XML document, or a syntax error of `src` with the line and column.
pub(crate) fn parse_document<'input>(
    text: &'input str,
    src: &str,
) -> Result<Document<'input>, ModelError> {
    Document::parse(text).map_err(|e| {
        let pos = e.pos();
        ModelError::syntax(
            src,
            "XML",
            format!("malformed XML at line {}, column {}: {e}", pos.row, pos.col),
        )
    })
}
