//! Errors of writing the tables.

use thiserror::Error;

/// What went wrong writing the tables.
#[derive(Debug, Error)]
pub enum TablesError {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The picture could not be drawn.
    #[error(transparent)]
    Plot(#[from] aprr_plot::PlotError),
    /// A results page lacks the markers the generated section goes between.
    #[error("{path}: no `{marker}` line; the generated section goes between `{BEGIN}` and `{END}`")]
    NoMarker {
        /// The page.
        path: String,
        /// The missing marker.
        marker: &'static str,
    },
}

/// The line before the generated section of a results page.
pub const BEGIN: &str = "<!-- aprr reproduce: begin -->";
/// The line after it.
pub const END: &str = "<!-- aprr reproduce: end -->";
