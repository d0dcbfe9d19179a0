//! Running tasks: shard K of N takes the tasks at positions K, K + N, K + 2N, ... of the
//! manifest; each task writes `results/<id>.json` atomically (a temporary file renamed into
//! place, so a result is whole or absent) and is skipped where its result exists, so a killed
//! shard resumes where it stopped. No coordinator, no lock: tasks of different shards never
//! write the same file.
//!
//! A result holds only what the run determines (the optimizer's search counts evaluations,
//! never time), so it is the same bytes whether its task ran alone, in a shard or after a
//! restart; the wall time goes to `timings/<id>.json` beside it.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::manifest::{Manifest, Task, FORMAT};
use super::CampaignError;
use crate::optim::{self, Budget, Method, StopReason};
use crate::problem::Problem;

/// Shard `index` of `count` (0 <= index < count).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// K, from 0.
    pub index: usize,
    /// N.
    pub count: usize,
}

impl Shard {
    /// The whole campaign as one shard.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// `K/N` (K from 0 to N - 1), or `auto` / `auto/N` from the job runner's index
    /// variables (see [`Shard::from_env`]).
    pub fn parse(text: &str, env: &dyn Fn(&str) -> Option<String>) -> Result<Shard, String> {
        let text = text.trim();
        if let Some(rest) = text.strip_prefix("auto") {
            let count = match rest.strip_prefix('/') {
                Some(n) => Some(
                    n.parse::<usize>()
                        .map_err(|_| format!("\"{text}\": N is not a whole number"))?,
                ),
                None if rest.is_empty() => None,
                None => return Err(format!("\"{text}\": write auto or auto/N")),
            };
            return Shard::from_env(count, env);
        }
        let (k, n) = text.split_once('/').ok_or_else(|| {
            format!("\"{text}\": write K/N (shard K of N, K from 0), auto or auto/N")
        })?;
        let k: usize = k
            .trim()
            .parse()
            .map_err(|_| format!("\"{text}\": K is not a whole number"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| format!("\"{text}\": N is not a whole number"))?;
        Shard::new(k, n).map_err(|e| format!("\"{text}\": {e}"))
    }

    /// Shard `index` of `count`, checked.
    pub fn new(index: usize, count: usize) -> Result<Shard, String> {
        if count == 0 {
            return Err("N must be at least 1".into());
        }
        if index >= count {
            return Err(format!(
                "K = {index} is not below N = {count} (shards are numbered from 0)"
            ));
        }
        Ok(Shard { index, count })
    }

    /// The shard from the job runner's environment: `CENTRODE_SHARD_INDEX` and
    /// `CENTRODE_SHARD_COUNT`; Slurm's `SLURM_ARRAY_TASK_ID` with `SLURM_ARRAY_TASK_COUNT`
    /// (or `SLURM_ARRAY_TASK_MIN` and `_MAX`: K = ID - MIN, N = MAX - MIN + 1); a Kubernetes
    /// indexed Job's `JOB_COMPLETION_INDEX` or an AWS Batch array job's
    /// `AWS_BATCH_JOB_ARRAY_INDEX`, whose count (not in their environment) is `count` or
    /// `CENTRODE_SHARD_COUNT`.
    pub fn from_env(
        count: Option<usize>,
        env: &dyn Fn(&str) -> Option<String>,
    ) -> Result<Shard, String> {
        let number = |name: &str| -> Result<Option<usize>, String> {
            env(name)
                .map(|v| {
                    v.trim()
                        .parse::<usize>()
                        .map_err(|_| format!("{name}={v} is not a whole number"))
                })
                .transpose()
        };
        let given = match count {
            Some(n) => Some(n),
            None => number("CENTRODE_SHARD_COUNT")?,
        };
        let finish = |k: usize, n: Option<usize>, from: &str| -> Result<Shard, String> {
            let n = n.ok_or_else(|| format!("--shard auto: {from} gives the index; give the count as auto/N or CENTRODE_SHARD_COUNT"))?;
            Shard::new(k, n).map_err(|e| format!("--shard auto ({from}): {e}"))
        };
        if let Some(k) = number("CENTRODE_SHARD_INDEX")? {
            return finish(k, given, "CENTRODE_SHARD_INDEX");
        }
        if let Some(id) = number("SLURM_ARRAY_TASK_ID")? {
            let min = number("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let n = match (
                given,
                number("SLURM_ARRAY_TASK_COUNT")?,
                number("SLURM_ARRAY_TASK_MAX")?,
            ) {
                (Some(n), _, _) | (None, Some(n), _) => Some(n),
                (None, None, Some(max)) => Some(max + 1 - min.min(max)),
                _ => None,
            };
            let k = id.checked_sub(min).ok_or_else(|| {
                format!("SLURM_ARRAY_TASK_ID={id} is below SLURM_ARRAY_TASK_MIN={min}")
            })?;
            return finish(k, n, "SLURM_ARRAY_TASK_ID");
        }
        for name in ["JOB_COMPLETION_INDEX", "AWS_BATCH_JOB_ARRAY_INDEX"] {
            if let Some(k) = number(name)? {
                return finish(k, given, name);
            }
        }
        Err("--shard auto: none of CENTRODE_SHARD_INDEX, SLURM_ARRAY_TASK_ID, JOB_COMPLETION_INDEX, AWS_BATCH_JOB_ARRAY_INDEX is set".into())
    }

    /// Whether the task at `position` of the manifest is this shard's.
    pub fn holds(&self, position: usize) -> bool {
        position % self.count == self.index
    }
}

/// What a task's run determined: the same bytes wherever and whenever it ran.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TaskResult {
    /// [`FORMAT`].
    pub format: u32,
    /// The task's id.
    pub id: String,
    /// The problem's hash.
    pub problem: String,
    /// The optimizer.
    pub optimizer: String,
    /// The seed.
    pub seed: u64,
    /// The budget (evaluations).
    pub budget: u64,
    /// The centrode version that ran it.
    pub centrode: String,
    /// The best objective F (null where infinite).
    pub best: Option<f64>,
    /// The best design (in the optimizer's variables).
    pub design: Vec<f64>,
    /// Objective evaluations.
    pub evaluations: u64,
    /// Of which with gradient.
    pub gradient_evaluations: u64,
    /// Why the run stopped.
    pub stop: StopReason,
    /// Whether the best design holds every constraint and assembles.
    pub feasible: bool,
    /// (evaluations, best objective) after each improvement.
    pub history: Vec<(u64, f64)>,
}

impl TaskResult {
    /// The best objective (infinite where none was finite).
    pub fn best_f(&self) -> f64 {
        self.best.unwrap_or(f64::INFINITY)
    }
}

/// The wall time of a task's run (not part of its result).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TaskTiming {
    /// The task's id.
    pub id: String,
    /// Wall-clock seconds of the run.
    pub seconds: f64,
    /// Worker threads.
    pub threads: usize,
    /// The host it ran on (`HOSTNAME`, else /etc/hostname).
    pub host: String,
}

/// `dir/results/<id>.json`.
pub fn result_path(dir: &Path, id: &str) -> PathBuf {
    dir.join("results").join(format!("{id}.json"))
}

/// `dir/timings/<id>.json`.
pub fn timing_path(dir: &Path, id: &str) -> PathBuf {
    dir.join("timings").join(format!("{id}.json"))
}

fn host() -> String {
    std::env::var("HOSTNAME")
        .ok()
        .or_else(|| std::fs::read_to_string("/etc/hostname").ok())
        .map(|h| h.trim().to_string())
        .unwrap_or_default()
}

/// Runs `task` of `manifest` (the campaign folder `dir`) and writes its result and timing;
/// None where `interrupt` stopped it (nothing is written then).
pub fn run_task(
    dir: &Path,
    manifest: &Manifest,
    task: &Task,
    interrupt: Arc<AtomicBool>,
) -> Result<Option<TaskResult>, CampaignError> {
    let entry = manifest.problems.get(task.problem).ok_or_else(|| {
        CampaignError::file(
            &dir.join(super::MANIFEST),
            format!("task {} names no problem", task.id),
        )
    })?;
    let path = manifest.snapshot(dir, task.problem);
    let problem = Problem::load(&path)?;
    problem.validate()?;
    let sp = problem.synthesis()?;
    let method = Method::parse(&task.optimizer).ok_or_else(|| {
        CampaignError::file(
            &dir.join(super::MANIFEST),
            format!("task {}: unknown optimizer \"{}\"", task.id, task.optimizer),
        )
    })?;
    let settings = optim::Settings {
        seed: task.seed,
        ..problem.optimizer_settings()?
    };
    let budget = Budget::new(method, Some(task.budget), None)
        .map_err(|e| {
            CampaignError::file(&dir.join(super::MANIFEST), format!("task {}: {e}", task.id))
        })?
        .with_interrupt(interrupt);
    let r = crate::synthesis::with_threads(manifest.threads, || {
        optim::run(method, &sp, &settings, &budget, None)
    })
    .map_err(|e| CampaignError::file(&path, e.to_string()))?;
    if r.stop == StopReason::Interrupted {
        return Ok(None);
    }
    let result = TaskResult {
        format: FORMAT,
        id: task.id.clone(),
        problem: entry.hash.clone(),
        optimizer: task.optimizer.clone(),
        seed: task.seed,
        budget: task.budget,
        centrode: env!("CARGO_PKG_VERSION").to_string(),
        best: r.best_f.is_finite().then_some(r.best_f),
        design: r.best_z.clone(),
        evaluations: r.evaluations,
        gradient_evaluations: r.gradient_evaluations,
        stop: r.stop,
        feasible: r.feasible,
        history: r
            .history
            .iter()
            .filter(|h| h.1.is_finite())
            .map(|h| (h.0, h.1))
            .collect(),
    };
    let timing = TaskTiming {
        id: task.id.clone(),
        seconds: r.seconds,
        threads: manifest.threads,
        host: host(),
    };
    let io = |p: &Path, e: std::io::Error| CampaignError::file(p, e.to_string());
    for sub in ["results", "timings"] {
        std::fs::create_dir_all(dir.join(sub)).map_err(|e| io(&dir.join(sub), e))?;
    }
    let tp = timing_path(dir, &task.id);
    crate::files::write_atomic(&tp, &json_bytes(&timing)).map_err(|e| io(&tp, e))?;
    let rp = result_path(dir, &task.id);
    crate::files::write_atomic(&rp, &json_bytes(&result)).map_err(|e| io(&rp, e))?;
    Ok(Some(result))
}

/// `value` as pretty JSON with a final newline.
pub(crate) fn json_bytes<T: Serialize>(value: &T) -> Vec<u8> {
    let mut v = serde_json::to_vec_pretty(value).unwrap_or_default();
    v.push(b'\n');
    v
}

/// Reads a result file; the message says what is wrong with it.
pub fn read_result(path: &Path) -> Result<TaskResult, String> {
    let text = crate::problem::read_bounded(path, 1 << 30)?;
    let r: TaskResult =
        serde_json::from_str(&text).map_err(|e| format!("not a task result: {e}"))?;
    if r.format != FORMAT {
        return Err(format!(
            "format {} (this centrode reads {FORMAT})",
            r.format
        ));
    }
    Ok(r)
}

/// What a shard did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ShardRun {
    /// The shard's tasks.
    pub tasks: usize,
    /// Run now.
    pub ran: usize,
    /// Skipped: their results existed.
    pub skipped: usize,
    /// Stopped by the interrupt (the rest not started).
    pub interrupted: bool,
}

/// Runs the tasks of `shard` whose results do not exist yet, in manifest order; `progress`
/// is called after each task with (done, of, task).
pub fn run_shard(
    dir: &Path,
    manifest: &Manifest,
    shard: Shard,
    interrupt: Arc<AtomicBool>,
    progress: &dyn Fn(usize, usize, &Task),
) -> Result<ShardRun, CampaignError> {
    let mine: Vec<&Task> = manifest
        .tasks
        .iter()
        .enumerate()
        .filter(|(i, _)| shard.holds(*i))
        .map(|(_, t)| t)
        .collect();
    let mut run = ShardRun {
        tasks: mine.len(),
        ..ShardRun::default()
    };
    for (k, task) in mine.iter().enumerate() {
        if result_path(dir, &task.id).is_file() {
            run.skipped += 1;
        } else {
            // A temporary file of this task left by a killed run: the task is this shard's only.
            remove_temporaries(&dir.join("results"), &task.id);
            remove_temporaries(&dir.join("timings"), &task.id);
            if run_task(dir, manifest, task, interrupt.clone())?.is_none() {
                run.interrupted = true;
                return Ok(run);
            }
            run.ran += 1;
        }
        progress(k + 1, mine.len(), task);
    }
    Ok(run)
}

/// Removes `dir/.<id>.json.tmp*`.
fn remove_temporaries(dir: &Path, id: &str) {
    let prefix = format!(".{id}.json.tmp");
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            if e.file_name()
                .to_str()
                .is_some_and(|n| n.starts_with(&prefix))
            {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
}
