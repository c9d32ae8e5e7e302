//! Why a figure could not be made ([`FigureError`]).

use std::path::{Path, PathBuf};

use plotters::prelude::DrawingAreaErrorKind;
use thiserror::Error;

use crate::io::OutputError;

/// Why a figure could not be made.
#[derive(Debug, Error)]
pub enum FigureError {
    /// No usable font for the text.
    #[error("{0}")]
    Font(String),
    /// The runs cannot be drawn as these figures (checked first).
    #[error("{0}")]
    Runs(String),
    /// The drawing library failed.
    #[error("drawing{}: {message}", file.as_ref().map(|f| format!(" {}", crate::sim::param::shown(&f))).unwrap_or_default())]
    Draw {
        /// The file being drawn, when known.
        file: Option<PathBuf>,
        /// The library's message.
        message: String,
    },
    /// The PNG could not be encoded.
    #[error("encoding a PNG: {0}")]
    Encode(#[from] png::EncodingError),
    /// A file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// One of the above, while drawing the figures of a named run.
    #[error("drawing the figures of {stem}: {source}")]
    Of {
        /// The run (its CSV's file stem).
        stem: String,
        /// What went wrong.
        source: Box<FigureError>,
    },
}

impl FigureError {
    /// The error, naming `file` if it is a drawing error.
    pub(super) fn in_file(self, file: &Path) -> FigureError {
        match self {
            FigureError::Draw { message, .. } => FigureError::Draw {
                file: Some(file.to_path_buf()),
                message,
            },
            other => other,
        }
    }
}

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for FigureError {
    fn from(e: DrawingAreaErrorKind<E>) -> FigureError {
        FigureError::Draw {
            file: None,
            message: e.to_string(),
        }
    }
}
