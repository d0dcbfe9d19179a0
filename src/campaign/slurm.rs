//! Slurm scripts of a planned campaign: `campaign.sbatch` (a job array, one shard per array
//! task, `centrode campaign run DIR --shard auto`), `merge.sbatch` (the merge) and
//! `submit.sh`, which submits the array and the merge as a job that starts after every array
//! task succeeded (`--dependency=afterok:<array job>`).

use std::path::Path;

use super::manifest::Manifest;

/// The scripts: (file name, text), for the campaign folder `dir` (absolute, as the compute
/// nodes see it) and the program `command` the nodes run.
pub fn scripts(manifest: &Manifest, dir: &Path, command: &str) -> Vec<(String, String)> {
    let s = &manifest.slurm;
    let tasks = manifest.tasks.len().max(1);
    let shards = s.shards.unwrap_or(tasks.min(100)).min(tasks).max(1);
    let dir_text = dir.display().to_string();
    let q = |t: &str| shell_quote(t);
    let head = |name: &str, extra: &[String]| -> String {
        let mut lines = vec![
            "#!/bin/bash".to_string(),
            format!("#SBATCH --job-name={name}"),
            format!("#SBATCH --cpus-per-task={}", manifest.threads),
        ];
        lines.extend(extra.iter().cloned());
        if let Some(t) = &s.time {
            lines.push(format!("#SBATCH --time={t}"));
        }
        if let Some(m) = &s.memory {
            lines.push(format!("#SBATCH --mem={m}"));
        }
        if let Some(p) = &s.partition {
            lines.push(format!("#SBATCH --partition={p}"));
        }
        if let Some(a) = &s.account {
            lines.push(format!("#SBATCH --account={a}"));
        }
        for o in &s.options {
            lines.push(format!("#SBATCH {o}"));
        }
        lines.join("\n")
    };
    let limit = s.limit.map(|l| format!("%{l}")).unwrap_or_default();
    let array = head(
        "centrode-campaign",
        &[
            format!("#SBATCH --array=0-{}{limit}", shards - 1),
            format!("#SBATCH --output={dir_text}/logs/shard-%A_%a.out"),
        ],
    );
    let merge = head(
        "centrode-merge",
        &[format!("#SBATCH --output={dir_text}/logs/merge-%j.out")],
    );
    let campaign = format!(
        "{array}\n# {tasks} tasks in {shards} shards: array task K runs shard K of {shards} (--shard auto reads\n# SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT); a task whose result exists is skipped, so a\n# requeued or resubmitted array resumes.\nset -euo pipefail\nexec {} campaign run {} --shard auto --quiet\n",
        q(command),
        q(&dir_text)
    );
    let merge = format!(
        "{merge}\nset -euo pipefail\nexec {} campaign merge {}\n",
        q(command),
        q(&dir_text)
    );
    let submit = format!(
        "#!/bin/bash\n# Submits the campaign's job array and its merge, which starts once every array task succeeded.\nset -euo pipefail\ncd {}\nmkdir -p logs\narray=$(sbatch --parsable campaign.sbatch)\narray=${{array%%;*}}\nmerge=$(sbatch --parsable --dependency=afterok:\"$array\" merge.sbatch)\necho \"submitted the array job $array ({shards} shards) and the merge job ${{merge%%;*}}\"\n",
        q(&dir_text)
    );
    vec![
        ("campaign.sbatch".into(), campaign),
        ("merge.sbatch".into(), merge),
        ("submit.sh".into(), submit),
    ]
}

/// `text` as one shell word.
fn shell_quote(text: &str) -> String {
    if !text.is_empty()
        && text
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "/._-+=:,@".contains(c))
    {
        text.to_string()
    } else {
        format!("'{}'", text.replace('\'', "'\\''"))
    }
}
