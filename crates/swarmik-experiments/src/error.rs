//! The experiments crate's error type.

use std::path::PathBuf;

/// Everything that can go wrong while defining, running, merging or reporting an experiment.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The experiment configuration is not usable.
    #[error("invalid experiment configuration: {0}")]
    InvalidConfig(String),
    /// A file or folder could not be created, read or written.
    #[error("{action} `{path}`: {source}")]
    Io {
        /// What was being attempted ("cannot create folder", ...).
        action: &'static str,
        /// The path concerned.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// `experiment.json` is missing, unreadable or not a manifest.
    #[error("bad manifest `{path}`: {message}")]
    Manifest {
        /// The manifest's path.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// The folder already holds results of a different configuration.
    #[error(
        "`{dir}` holds results of a different experiment configuration (differs in: {differences}); \
         use another output folder or rerun with the original settings"
    )]
    ConfigMismatch {
        /// The folder.
        dir: PathBuf,
        /// The top-level configuration fields that differ.
        differences: String,
    },
    /// The folder was started as a different shard.
    #[error(
        "`{dir}` was started as shard {existing}, not {requested}; give each shard its own folder"
    )]
    ShardMismatch {
        /// The folder.
        dir: PathBuf,
        /// The shard recorded in the manifest.
        existing: String,
        /// The shard asked for now.
        requested: String,
    },
    /// The output folder holds files but no experiment.
    #[error(
        "`{dir}` is not empty and holds no experiment ({entries}); \
         give an empty or new folder, or an experiment folder to resume"
    )]
    ForeignFolder {
        /// The folder.
        dir: PathBuf,
        /// Some of the files found.
        entries: String,
    },
    /// Another process is running an experiment in the folder.
    #[error("`{dir}` is in use by {holder}; wait for it to finish or use another folder")]
    Locked {
        /// The folder.
        dir: PathBuf,
        /// `process PID` of the holder.
        holder: String,
    },
    /// The executor failed on one run.
    #[error("run {run} of cell `{cell}` failed: {message}")]
    Executor {
        /// The cell's label.
        cell: String,
        /// The run index.
        run: usize,
        /// The executor's message.
        message: String,
    },
    /// Two folders being merged hold different results for the same run.
    #[error("merge conflict: run {run} of cell `{cell}` differs between `{first}` and `{second}`")]
    MergeConflict {
        /// The cell's key.
        cell: String,
        /// The run index.
        run: usize,
        /// The folder whose record was kept.
        first: PathBuf,
        /// The folder with the conflicting record.
        second: PathBuf,
    },
    /// A plot could not be drawn.
    #[error("cannot draw `{path}`: {message}")]
    Plot {
        /// The plot file.
        path: PathBuf,
        /// The drawing backend's message.
        message: String,
    },
    /// A JSON value could not be encoded.
    #[error("cannot encode JSON: {0}")]
    Json(#[from] serde_json::Error),
}

/// Result alias of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    pub(crate) fn io(
        action: &'static str,
        path: impl Into<PathBuf>,
        source: std::io::Error,
    ) -> Self {
        Error::Io {
            action,
            path: path.into(),
            source,
        }
    }
}

/// `a, b, c` for up to `max` items, then `… and N more`: error messages stay short.
pub fn short_list(items: &[String], max: usize) -> String {
    let shown = items
        .iter()
        .take(max)
        .cloned()
        .collect::<Vec<_>>()
        .join(", ");
    if items.len() > max {
        format!("{shown}, … and {} more", items.len() - max)
    } else {
        shown
    }
}
