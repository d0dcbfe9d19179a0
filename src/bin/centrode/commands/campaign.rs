//! `centrode campaign plan|run|merge|slurm`: problems x optimizers x seeds x budgets as tasks
//! with stable ids, run by shards (a Slurm job array or any runner with an index), resumable,
//! merged into one comparison ([`centrode::campaign`]).

use std::path::PathBuf;

use anyhow::{Context, Result};

use centrode::campaign::{self, Campaign, Manifest, Shard};
use centrode::report::{write_atomic, write_set};

use super::interrupt_flag;

/// `centrode campaign ...`.
#[derive(Debug, Clone, clap::Subcommand)]
pub enum Args {
    /// Plan a campaign file into DIR: DIR/manifest.json with every task's stable id, and a
    /// copy of each problem (with its target files) that the tasks run on.
    Plan {
        /// Campaign file (TOML).
        file: PathBuf,
        /// The campaign folder (on a file system every shard sees).
        #[arg(long)]
        out: PathBuf,
    },
    /// Run the tasks of one shard whose results do not exist yet (each writes
    /// DIR/results/<id>.json atomically; a killed shard resumes where it stopped).
    Run {
        /// The campaign folder.
        dir: PathBuf,
        /// K/N: shard K of N (K from 0; task i is shard i mod N's); auto or auto/N: from the
        /// job runner (SLURM_ARRAY_TASK_ID and _COUNT, JOB_COMPLETION_INDEX,
        /// AWS_BATCH_JOB_ARRAY_INDEX, CENTRODE_SHARD_INDEX and _COUNT).
        #[arg(long, default_value = "0/1")]
        shard: String,
        /// No progress lines.
        #[arg(long)]
        quiet: bool,
    },
    /// Merge the results into DIR/merged/: per problem and budget the tables and convergence
    /// plot of compare, the summary across problems, performance and data profiles. Exits
    /// with status 1 where tasks are missing (listed in merged/missing.csv).
    Merge {
        /// The campaign folder.
        dir: PathBuf,
        /// Also write each plot as PNG (rendered by resvg).
        #[arg(long)]
        png: bool,
    },
    /// Write DIR/campaign.sbatch (a job array of the shards), DIR/merge.sbatch and
    /// DIR/submit.sh (submits both, the merge after every shard succeeded).
    Slurm {
        /// The campaign folder.
        dir: PathBuf,
    },
}

/// Runs `centrode campaign ...`.
pub fn command(a: &Args) -> Result<()> {
    match a {
        Args::Plan { file, out } => {
            let c = Campaign::load(file)?;
            let m = campaign::plan(&c, out)?;
            say!(
                "planned {} tasks ({} problem(s) x {} optimizer(s) x {} seed(s) x {} budget(s)) into {}/manifest.json",
                m.tasks.len(),
                m.problems.len(),
                m.optimizers.len(),
                m.seeds.len(),
                m.budgets.len(),
                out.display()
            );
            for p in &m.problems {
                say!(
                    "  {}: {} ({} variables, problem {})",
                    p.name,
                    p.source,
                    p.variables,
                    &p.hash[..16]
                );
            }
            Ok(())
        }
        Args::Run { dir, shard, quiet } => {
            let interrupt = interrupt_flag();
            let m = Manifest::load(dir)?;
            let shard = Shard::parse(shard, &|k| std::env::var(k).ok())
                .map_err(|e| anyhow::anyhow!("--shard {e}"))?;
            let progress = |done: usize, of: usize, t: &campaign::Task| {
                if !quiet {
                    say!(
                        "shard {}/{}: {done}/{of} {} {} seed {} budget {} ({})",
                        shard.index,
                        shard.count,
                        m.problems[t.problem].name,
                        t.optimizer,
                        t.seed,
                        t.budget,
                        t.id
                    );
                }
            };
            let r = campaign::run_shard(dir, &m, shard, interrupt, &progress)?;
            say!(
                "shard {}/{}: {} tasks, {} run, {} skipped (results existed){}",
                shard.index,
                shard.count,
                r.tasks,
                r.ran,
                r.skipped,
                if r.interrupted {
                    "; interrupted: the task under way wrote nothing, run the shard again to resume"
                } else {
                    ""
                }
            );
            if r.interrupted {
                anyhow::bail!("interrupted");
            }
            Ok(())
        }
        Args::Merge { dir, png } => {
            let m = Manifest::load(dir)?;
            let merged = campaign::merge::merge(dir, &m)?;
            let out = dir.join("merged");
            let mut files: Vec<(String, centrode::report::Content)> = merged
                .files
                .iter()
                .map(|(n, b)| (n.clone(), b.clone().into()))
                .collect();
            if *png {
                for (name, bytes) in merged.files.iter().filter(|(n, _)| n.ends_with(".svg")) {
                    let (n, b) = super::png_of(name, &String::from_utf8_lossy(bytes))?;
                    files.push((n, b.into()));
                }
            }
            write_set(&out, "campaign merge", &files)
                .with_context(|| format!("writing {}", out.display()))?;
            say!(
                "merged {} of {} results into {}/ (summary.md, summary.csv, profiles, one folder per problem)",
                merged.results,
                m.tasks.len(),
                out.display()
            );
            for r in &merged.rejected {
                say!("rejected results/{}: {}", r.file, r.reason);
            }
            if !merged.temporaries.is_empty() {
                say!("{} temporary file(s) of killed runs in results/ (removed when their tasks run)", merged.temporaries.len());
            }
            if !merged.missing.is_empty() {
                // Incomplete, not an error of input: the tables are written (status 1, where
                // a bad file gives 2).
                eprintln!(
                    "incomplete: {} of {} tasks have no result (listed in {}/missing.csv); run their shards again",
                    merged.missing.len(),
                    m.tasks.len(),
                    out.display()
                );
                std::process::exit(1);
            }
            Ok(())
        }
        Args::Slurm { dir } => {
            let m = Manifest::load(dir)?;
            let abs = std::path::absolute(dir).with_context(|| format!("{}", dir.display()))?;
            let command = match &m.slurm.command {
                Some(c) => c.clone(),
                None => std::env::current_exe()
                    .context("the path of this program (set [slurm] command in the campaign file)")?
                    .display()
                    .to_string(),
            };
            std::fs::create_dir_all(abs.join("logs"))
                .with_context(|| format!("creating {}/logs", abs.display()))?;
            for (name, text) in campaign::slurm::scripts(&m, &abs, &command) {
                let p = abs.join(&name);
                write_atomic(&p, text.as_bytes())
                    .with_context(|| format!("writing {}", p.display()))?;
                #[cfg(unix)]
                {
                    use std::os::unix::fs::PermissionsExt;
                    let _ = std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o755));
                }
            }
            say!(
                "wrote {0}/campaign.sbatch, {0}/merge.sbatch and {0}/submit.sh: run bash {0}/submit.sh",
                abs.display()
            );
            Ok(())
        }
    }
}
