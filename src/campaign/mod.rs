//! Campaigns: problems x optimizers x seeds x budgets as independent tasks with stable ids,
//! run by shards of any job runner (a Slurm job array, a Kubernetes indexed Job, an AWS
//! Batch array job, GNU parallel), resumable, merged into one comparison.
//!
//! The data flow: the campaign file ([`mod@file`]) -> the plan ([`manifest`]: every task with
//! its id, a snapshot of every problem) -> shards running tasks into `results/` ([`run`]) ->
//! the merge into tables and profiles (`merge`, with the `report` feature) and the Slurm
//! scripts (`slurm`).

pub mod file;
pub mod manifest;
#[cfg(feature = "report")]
pub mod merge;
pub mod run;
pub mod slurm;

use std::path::{Path, PathBuf};

pub use file::{Campaign, CampaignSpec, Seeds, SlurmSpec};
pub use manifest::{plan, task_id, Manifest, ProblemEntry, Task, MANIFEST};
pub use run::{
    read_result, result_path, run_shard, run_task, Shard, ShardRun, TaskResult, TaskTiming,
};

/// A campaign that cannot be planned, run or merged: the file (or folder) and what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CampaignError {
    /// A campaign, manifest, problem snapshot or result file is wrong or unreadable.
    #[error("{}: {message}", path.display())]
    File {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A problem file is wrong.
    #[error(transparent)]
    Problem(#[from] crate::error::ProblemError),
}

impl CampaignError {
    /// An error about `path`.
    pub fn file(path: &Path, message: String) -> CampaignError {
        CampaignError::File {
            path: path.to_path_buf(),
            message,
        }
    }
}
