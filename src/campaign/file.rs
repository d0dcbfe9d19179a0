//! The campaign file: which problems, optimizers, seeds and budgets (TOML).
//!
//! ```toml
//! problems = ["../problems/path_case*.toml", "../problems/knee_fourbar.toml"]
//! optimizers = ["auto", "lm", "de"]
//! seeds = { from = 1, to = 30 }      # or a list: seeds = [1, 2, 7]
//! budgets = [3000, 30000]            # objective evaluations per run
//! threads = 1                        # worker threads of one task (default 1)
//! tolerance = 1e-2                   # success threshold (default: each problem's own)
//! profile_tolerance = 1e-3           # tau of the profiles' convergence test (default 1e-3)
//!
//! [slurm]                            # resources of `centrode campaign slurm`
//! shards = 8                         # array tasks (default: the tasks, at most 100)
//! limit = 4                          # at most this many at once (--array=...%limit)
//! time = "02:00:00"
//! memory = "2G"
//! partition = "short"
//! account = "lab"
//! command = "/shared/bin/centrode"   # the program on the compute nodes (default: this one)
//! options = ["--qos=normal"]         # further #SBATCH lines
//! ```
//!
//! Problem paths are relative to the campaign file; `*`, `?` and `[...]` match within one
//! path component (a pattern that matches nothing is an error, as is a problem listed twice).

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::CampaignError;
use crate::optim::Method;

/// Seeds as a range or a list.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum Seeds {
    /// `{ from = 1, to = 30 }`: every seed from `from` to `to`.
    Range {
        /// The first seed.
        from: u64,
        /// The last seed (included).
        to: u64,
    },
    /// `[1, 2, 7]`.
    List(Vec<u64>),
}

/// The `[slurm]` table.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlurmSpec {
    /// Array tasks (shards); default: the number of tasks, at most 100.
    pub shards: Option<usize>,
    /// At most this many array tasks at once (`%limit`).
    pub limit: Option<usize>,
    /// Wall time of one array task (`--time`).
    pub time: Option<String>,
    /// Memory of one array task (`--mem`).
    pub memory: Option<String>,
    /// `--partition`.
    pub partition: Option<String>,
    /// `--account`.
    pub account: Option<String>,
    /// The centrode program as the compute nodes run it (default: this program's path).
    pub command: Option<String>,
    /// Further `#SBATCH` options, one per line (`--qos=normal`).
    #[serde(default)]
    pub options: Vec<String>,
}

/// A campaign file as written.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CampaignSpec {
    /// Problem files (paths or patterns, relative to the campaign file).
    pub problems: Vec<String>,
    /// Optimizer names as `--optimizer` takes them.
    pub optimizers: Vec<String>,
    /// Seeds.
    pub seeds: Seeds,
    /// Objective evaluations per run.
    pub budgets: Vec<u64>,
    /// Worker threads of one task.
    #[serde(default = "one")]
    pub threads: usize,
    /// Success threshold on the objective (default: each problem's tolerance).
    pub tolerance: Option<f64>,
    /// tau of the profiles' convergence test f <= f_L + tau (f_0 - f_L).
    #[serde(default = "milli")]
    pub profile_tolerance: f64,
    /// Slurm resources.
    #[serde(default)]
    pub slurm: SlurmSpec,
}

fn one() -> usize {
    1
}

fn milli() -> f64 {
    1e-3
}

/// A campaign file read and checked: problem files found, optimizers parsed.
#[derive(Debug, Clone)]
pub struct Campaign {
    /// The campaign file.
    pub path: PathBuf,
    /// The problem files, in the order listed (a pattern's matches sorted by name).
    pub problems: Vec<PathBuf>,
    /// The optimizers.
    pub optimizers: Vec<Method>,
    /// The seeds, in the order listed.
    pub seeds: Vec<u64>,
    /// The budgets (evaluations), in the order listed.
    pub budgets: Vec<u64>,
    /// The file as written.
    pub spec: CampaignSpec,
}

impl Campaign {
    /// Reads and checks the campaign file at `path`.
    pub fn load(path: &Path) -> Result<Campaign, CampaignError> {
        let text = crate::problem::read_bounded(path, crate::problem::MAX_FILE_BYTES)
            .map_err(|m| CampaignError::file(path, m))?;
        Self::parse(path, &text)
    }

    /// Parses and checks campaign text; `path` names it in messages and anchors the problems'
    /// relative paths.
    pub fn parse(path: &Path, text: &str) -> Result<Campaign, CampaignError> {
        let bad = |entry: &str, m: String| CampaignError::file(path, format!("{entry}: {m}"));
        let spec: CampaignSpec = toml::from_str(text).map_err(|e| {
            let at = e
                .span()
                .map(|s| {
                    let line = text[..s.start.min(text.len())].matches('\n').count() + 1;
                    format!("line {line}: ")
                })
                .unwrap_or_default();
            CampaignError::file(path, format!("{at}{}", e.message()))
        })?;
        if spec.problems.is_empty() {
            return Err(bad("problems", "lists no problem file".into()));
        }
        if spec.optimizers.is_empty() {
            return Err(bad("optimizers", "lists no optimizer".into()));
        }
        let mut optimizers = Vec::new();
        for name in &spec.optimizers {
            let m = Method::parse(name.trim()).ok_or_else(|| {
                bad(
                    "optimizers",
                    format!(
                        "unknown optimizer \"{name}\" (choose one of {})",
                        Method::names()
                    ),
                )
            })?;
            if optimizers.contains(&m) {
                return Err(bad("optimizers", format!("\"{name}\" is listed twice")));
            }
            optimizers.push(m);
        }
        let seeds: Vec<u64> = match &spec.seeds {
            Seeds::Range { from, to } if from > to => {
                return Err(bad("seeds", format!("from = {from} is after to = {to}")))
            }
            Seeds::Range { from, to } if to - from >= 1_000_000 => {
                return Err(bad("seeds", "more than a million seeds".into()))
            }
            Seeds::Range { from, to } => (*from..=*to).collect(),
            Seeds::List(list) => list.clone(),
        };
        if seeds.is_empty() {
            return Err(bad("seeds", "lists no seed".into()));
        }
        if let Some(s) = seeds
            .iter()
            .enumerate()
            .find_map(|(i, s)| seeds[..i].contains(s).then_some(s))
        {
            return Err(bad("seeds", format!("seed {s} is listed twice")));
        }
        if spec.budgets.is_empty() {
            return Err(bad("budgets", "lists no budget".into()));
        }
        if spec.budgets.contains(&0) {
            return Err(bad(
                "budgets",
                "a budget must be at least 1 evaluation".into(),
            ));
        }
        if let Some(b) = spec
            .budgets
            .iter()
            .enumerate()
            .find_map(|(i, b)| spec.budgets[..i].contains(b).then_some(b))
        {
            return Err(bad("budgets", format!("{b} is listed twice")));
        }
        if spec.threads == 0 {
            return Err(bad("threads", "must be at least 1".into()));
        }
        if let Some(t) = spec.tolerance.filter(|t| !(t.is_finite() && *t >= 0.0)) {
            return Err(bad(
                "tolerance",
                format!("must be finite and non-negative, got {t}"),
            ));
        }
        if !(spec.profile_tolerance > 0.0 && spec.profile_tolerance < 1.0) {
            return Err(bad(
                "profile_tolerance",
                format!("must be between 0 and 1, got {}", spec.profile_tolerance),
            ));
        }
        if spec.slurm.shards == Some(0) || spec.slurm.limit == Some(0) {
            return Err(bad("slurm", "shards and limit must be at least 1".into()));
        }
        let base = path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let mut problems: Vec<PathBuf> = Vec::new();
        for pattern in &spec.problems {
            let full = lexical(&base.join(pattern));
            let matches: Vec<PathBuf> = if pattern.contains(['*', '?', '[']) {
                let text = full.to_str().ok_or_else(|| {
                    bad("problems", format!("\"{pattern}\": the path is not UTF-8"))
                })?;
                let mut found: Vec<PathBuf> = glob::glob(text)
                    .map_err(|e| bad("problems", format!("\"{pattern}\": {e}")))?
                    .filter_map(Result::ok)
                    .filter(|p| p.is_file())
                    .collect();
                found.sort();
                found
            } else if full.is_file() {
                vec![full]
            } else {
                return Err(bad(
                    "problems",
                    format!("\"{pattern}\": no such file ({})", full.display()),
                ));
            };
            if matches.is_empty() {
                return Err(bad("problems", format!("\"{pattern}\" matches no file")));
            }
            for m in matches {
                if problems.contains(&m) {
                    return Err(bad("problems", format!("{} is listed twice", m.display())));
                }
                problems.push(m);
            }
        }
        Ok(Campaign {
            path: path.to_path_buf(),
            problems,
            optimizers,
            seeds,
            budgets: spec.budgets.clone(),
            spec,
        })
    }
}

/// `path` with `.` and `dir/..` taken out lexically (`problems/campaigns/../a.toml` ->
/// `problems/a.toml`), as the manifest and the tables name it.
fn lexical(path: &Path) -> PathBuf {
    use std::path::Component;
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                let last = out.components().next_back();
                if matches!(last, Some(Component::Normal(_))) {
                    out.pop();
                } else if !matches!(last, Some(Component::RootDir | Component::Prefix(_))) {
                    out.push("..");
                }
            }
            other => out.push(other.as_os_str()),
        }
    }
    if out.as_os_str().is_empty() {
        out.push(".");
    }
    out
}
