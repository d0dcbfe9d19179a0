//! The plan of a campaign: `DIR/manifest.json`, every task with a stable id, and a snapshot
//! of each problem (with its target files) that the tasks run on.
//!
//! A problem's hash is SHA-256 over its text and, for each target file it names, the name
//! and the bytes; a task's id is the first 16 hex digits of SHA-256 over the format version,
//! the problem's hash, the optimizer, the seed and the budget. The optimizer's settings are
//! the problem file's `[synthesis.optimizer]`, so they are in the problem's hash: the same
//! campaign always plans the same ids, and a changed problem (or target file) new ones.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::file::{Campaign, SlurmSpec};
use super::CampaignError;
use crate::optim::OptimizationProblem;
use crate::problem::Problem;

/// The manifest's format version (in every task id).
pub const FORMAT: u32 = 1;

/// The manifest's file name in a campaign folder.
pub const MANIFEST: &str = "manifest.json";

/// One problem of a campaign.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProblemEntry {
    /// A short unique name (the file's stem; with the hash's first digits where two stems
    /// are the same): the folder of its tables in `merged/`.
    pub name: String,
    /// The file as the campaign named it.
    pub source: String,
    /// SHA-256 of its content (hex).
    pub hash: String,
    /// The snapshot the tasks load, relative to the campaign folder.
    pub snapshot: String,
    /// Its title.
    pub title: String,
    /// Its length unit.
    pub length_unit: String,
    /// Design variables n (the data profiles count budgets in n + 1 evaluations).
    pub variables: usize,
    /// The objective at the file's own design, f_0 of the profiles' convergence test.
    pub initial_objective: f64,
    /// The success threshold: the campaign's tolerance, else the problem's (None: no test).
    pub tolerance: Option<f64>,
}

/// One run: a problem, an optimizer, a seed, a budget.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Task {
    /// The stable id (16 hex digits).
    pub id: String,
    /// The problem's index in [`Manifest::problems`].
    pub problem: usize,
    /// The optimizer's name.
    pub optimizer: String,
    /// The seed.
    pub seed: u64,
    /// Objective evaluations.
    pub budget: u64,
}

/// A planned campaign.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// [`FORMAT`].
    pub format: u32,
    /// The centrode version that planned it.
    pub centrode: String,
    /// Worker threads of one task.
    pub threads: usize,
    /// tau of the profiles' convergence test.
    pub profile_tolerance: f64,
    /// The optimizers, in the campaign's order.
    pub optimizers: Vec<String>,
    /// The seeds.
    pub seeds: Vec<u64>,
    /// The budgets.
    pub budgets: Vec<u64>,
    /// The problems.
    pub problems: Vec<ProblemEntry>,
    /// Every task: problem by problem, budget by budget, optimizer by optimizer, seed by seed.
    pub tasks: Vec<Task>,
    /// The campaign's `[slurm]` table.
    pub slurm: SlurmSpec,
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// The id of a task (16 hex digits).
pub fn task_id(problem_hash: &str, optimizer: &str, seed: u64, budget: u64) -> String {
    let mut h = Sha256::new();
    h.update(format!(
        "centrode campaign task {FORMAT}\n{problem_hash}\n{optimizer}\n{seed}\n{budget}\n"
    ));
    hex(&h.finalize())[..16].to_string()
}

/// The target files a problem names, relative to its folder, each checked to lie inside it.
fn target_files(problem: &Problem) -> Result<Vec<String>, CampaignError> {
    let mut files = Vec::new();
    let Some(s) = problem.file.synthesis.as_ref() else {
        return Ok(files);
    };
    for (i, ts) in s.target.iter().enumerate() {
        let Some(f) = &ts.file else { continue };
        let p = Path::new(f);
        if p.is_absolute()
            || p.components()
                .any(|c| !matches!(c, std::path::Component::Normal(_)))
        {
            return Err(CampaignError::file(
                &problem.path,
                format!(
                    "synthesis.target[{i}].file: \"{f}\" is not a path inside the problem's folder (a campaign keeps a copy of each problem with the files beside it)"
                ),
            ));
        }
        if !files.contains(f) {
            files.push(f.clone());
        }
    }
    Ok(files)
}

/// Plans `campaign` into the folder `dir`: checks every problem, snapshots it into
/// `dir/problems/<hash>/`, writes `dir/manifest.json` (atomically) and returns the manifest.
pub fn plan(campaign: &Campaign, dir: &Path) -> Result<Manifest, CampaignError> {
    let io = |p: &Path, e: std::io::Error| CampaignError::file(p, e.to_string());
    std::fs::create_dir_all(dir.join("problems")).map_err(|e| io(dir, e))?;
    let mut problems: Vec<ProblemEntry> = Vec::new();
    for path in &campaign.problems {
        let problem = Problem::load(path)?;
        problem.validate()?;
        if problem.file.synthesis.is_none() {
            return Err(CampaignError::file(
                path,
                "has no [synthesis] section: a campaign runs optimizers on synthesis problems"
                    .into(),
            ));
        }
        let sp = problem.synthesis()?;
        let files = target_files(&problem)?;
        let mut h = Sha256::new();
        h.update(problem.text().as_bytes());
        let mut contents = Vec::new();
        for f in &files {
            let p = problem.dir().join(f);
            let bytes = std::fs::read(&p).map_err(|e| io(&p, e))?;
            h.update(format!("\0{f}\0{}\0", bytes.len()));
            h.update(&bytes);
            contents.push((f.clone(), bytes));
        }
        let hash = hex(&h.finalize());
        if let Some(other) = problems.iter().find(|p| p.hash == hash) {
            return Err(CampaignError::file(
                &campaign.path,
                format!(
                    "problems: {} and {} have the same content",
                    other.source,
                    path.display()
                ),
            ));
        }
        let file_name = path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or("problem.toml")
            .to_string();
        let folder = Path::new("problems").join(&hash[..16]);
        let snapshot = folder.join(&file_name);
        std::fs::create_dir_all(dir.join(&folder)).map_err(|e| io(dir, e))?;
        crate::files::write_atomic(&dir.join(&snapshot), problem.text().as_bytes())
            .map_err(|e| io(&dir.join(&snapshot), e))?;
        for (f, bytes) in &contents {
            let p = dir.join(&folder).join(f);
            if let Some(parent) = p.parent() {
                std::fs::create_dir_all(parent).map_err(|e| io(parent, e))?;
            }
            crate::files::write_atomic(&p, bytes).map_err(|e| io(&p, e))?;
        }
        let stem = path
            .file_stem()
            .and_then(|n| n.to_str())
            .unwrap_or("problem")
            .to_string();
        let initial_objective = crate::synthesis::objectives(&sp, &[sp.initial()])[0];
        problems.push(ProblemEntry {
            name: stem,
            source: path.display().to_string(),
            hash,
            snapshot: snapshot.to_str().unwrap_or_default().replace('\\', "/"),
            title: sp.title().to_string(),
            length_unit: sp.length_unit().to_string(),
            variables: sp.dim(),
            initial_objective,
            tolerance: campaign.spec.tolerance.or(sp.tolerance()),
        });
    }
    // Names unique: a stem shared by two problems takes the hash's first digits.
    let stems: Vec<String> = problems.iter().map(|p| p.name.clone()).collect();
    for p in problems.iter_mut() {
        if stems.iter().filter(|s| **s == p.name).count() > 1 {
            p.name = format!("{}-{}", p.name, &p.hash[..8]);
        }
    }
    let optimizers: Vec<String> = campaign.optimizers.iter().map(|m| m.name()).collect();
    let mut tasks = Vec::new();
    for (i, p) in problems.iter().enumerate() {
        for &budget in &campaign.budgets {
            for o in &optimizers {
                for &seed in &campaign.seeds {
                    tasks.push(Task {
                        id: task_id(&p.hash, o, seed, budget),
                        problem: i,
                        optimizer: o.clone(),
                        seed,
                        budget,
                    });
                }
            }
        }
    }
    let manifest = Manifest {
        format: FORMAT,
        centrode: env!("CARGO_PKG_VERSION").to_string(),
        threads: campaign.spec.threads,
        profile_tolerance: campaign.spec.profile_tolerance,
        optimizers,
        seeds: campaign.seeds.clone(),
        budgets: campaign.budgets.clone(),
        problems,
        tasks,
        slurm: campaign.spec.slurm.clone(),
    };
    let text = super::run::json_bytes(&manifest);
    let path = dir.join(MANIFEST);
    crate::files::write_atomic(&path, &text).map_err(|e| io(&path, e))?;
    Ok(manifest)
}

impl Manifest {
    /// Reads `dir/manifest.json`.
    pub fn load(dir: &Path) -> Result<Manifest, CampaignError> {
        let path = dir.join(MANIFEST);
        let text = crate::problem::read_bounded(&path, 1 << 30).map_err(|m| {
            CampaignError::file(
                &path,
                format!("{m} (plan the campaign first: centrode campaign plan FILE --out DIR)"),
            )
        })?;
        let m: Manifest = serde_json::from_str(&text)
            .map_err(|e| CampaignError::file(&path, format!("not a campaign manifest: {e}")))?;
        if m.format != FORMAT {
            return Err(CampaignError::file(
                &path,
                format!(
                    "format {} (this centrode reads format {FORMAT}): plan the campaign again",
                    m.format
                ),
            ));
        }
        if let Some(t) = m.tasks.iter().find(|t| t.problem >= m.problems.len()) {
            return Err(CampaignError::file(
                &path,
                format!(
                    "task {} names problem {} of {}",
                    t.id,
                    t.problem,
                    m.problems.len()
                ),
            ));
        }
        Ok(m)
    }

    /// The snapshot of problem `i` in the campaign folder `dir`.
    pub fn snapshot(&self, dir: &Path, i: usize) -> PathBuf {
        dir.join(&self.problems[i].snapshot)
    }
}
