//! Campaigns: stable task ids, shards that resume after a kill, merges that are the same
//! bytes whatever the sharding, and what a merge does with missing, corrupt or foreign files.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use centrode::campaign::{Campaign, Manifest, Shard};

fn centrode(args: &[&str]) -> (bool, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_centrode"))
        .args(args)
        .output()
        .expect("run centrode");
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn problems() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("problems")
}

/// A campaign file in `dir` over two shipped path problems: 2 optimizers x 3 seeds x 2
/// budgets x 2 problems = 24 tasks.
fn small_campaign(dir: &Path) -> PathBuf {
    let file = dir.join("campaign.toml");
    std::fs::write(
        &file,
        format!(
            "problems = [\"{}/path_case*.toml\"]\noptimizers = [\"lm\", \"de\"]\nseeds = {{ from = 1, to = 3 }}\nbudgets = [300, 1000]\nthreads = 1\n\n[slurm]\nshards = 3\nlimit = 2\ntime = \"00:10:00\"\n",
            problems().display()
        ),
    )
    .unwrap();
    file
}

/// Every file under `dir` (relative path -> bytes), but those named in `except`.
fn tree(dir: &Path, except: &[&str]) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            let name = p.strip_prefix(dir).unwrap().to_string_lossy().into_owned();
            if p.is_dir() {
                stack.push(p);
            } else if !except.iter().any(|x| name.ends_with(x)) {
                out.insert(name, std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

#[test]
fn a_campaign_plans_the_same_ids_again_and_new_ones_for_a_changed_problem() {
    let tmp = tempfile::tempdir().unwrap();
    let file = small_campaign(tmp.path());
    let c = Campaign::load(&file).unwrap();
    let a = centrode::campaign::plan(&c, &tmp.path().join("a")).unwrap();
    let b = centrode::campaign::plan(&c, &tmp.path().join("b")).unwrap();
    assert_eq!(a.tasks.len(), 24);
    assert_eq!(a, b);
    assert_eq!(
        std::fs::read(tmp.path().join("a/manifest.json")).unwrap(),
        std::fs::read(tmp.path().join("b/manifest.json")).unwrap()
    );
    let mut ids: Vec<&str> = a.tasks.iter().map(|t| t.id.as_str()).collect();
    ids.sort();
    ids.dedup();
    assert_eq!(ids.len(), 24, "ids are distinct");
    // A copy of path_case2 with one weight changed, and its target file beside it.
    let copy = tmp.path().join("changed");
    std::fs::create_dir_all(copy.join("data")).unwrap();
    let text = std::fs::read_to_string(problems().join("path_case2.toml")).unwrap();
    let data: Vec<_> = std::fs::read_dir(problems().join("data"))
        .unwrap()
        .flatten()
        .collect();
    for d in data {
        std::fs::copy(d.path(), copy.join("data").join(d.file_name())).unwrap();
    }
    std::fs::write(copy.join("path_case2.toml"), &text).unwrap();
    let same = Campaign::parse(
        &tmp.path().join("same.toml"),
        "problems = [\"changed/path_case2.toml\"]\noptimizers = [\"lm\"]\nseeds = [1]\nbudgets = [300]\n",
    )
    .unwrap();
    let m_same = centrode::campaign::plan(&same, &tmp.path().join("c")).unwrap();
    // The same content elsewhere: the same problem hash and task id.
    let original = a
        .tasks
        .iter()
        .find(|t| {
            a.problems[t.problem].name == "path_case2"
                && t.optimizer == "lm"
                && t.seed == 1
                && t.budget == 300
        })
        .unwrap();
    assert_eq!(m_same.tasks[0].id, original.id);
    std::fs::write(
        copy.join("path_case2.toml"),
        format!("{text}\n# a comment changes the content\n"),
    )
    .unwrap();
    let m_changed = centrode::campaign::plan(&same, &tmp.path().join("d")).unwrap();
    assert_ne!(m_changed.problems[0].hash, m_same.problems[0].hash);
    assert_ne!(m_changed.tasks[0].id, original.id);
}

#[test]
fn three_shards_one_killed_and_restarted_merge_to_the_bytes_of_one_unsharded_run() {
    let tmp = tempfile::tempdir().unwrap();
    let file = small_campaign(tmp.path());
    let file = file.to_str().unwrap();
    let whole = tmp.path().join("whole");
    let sharded = tmp.path().join("sharded");
    for d in [&whole, &sharded] {
        let (ok, _, err) = centrode(&["campaign", "plan", file, "--out", d.to_str().unwrap()]);
        assert!(ok, "{err}");
    }
    let (ok, out, err) = centrode(&["campaign", "run", whole.to_str().unwrap(), "--quiet"]);
    assert!(ok, "{out}{err}");
    assert!(out.contains("24 tasks, 24 run, 0 skipped"), "{out}");
    // Shard 1 of 3 killed once its first result is written, then run again.
    let manifest = Manifest::load(&sharded).unwrap();
    let mine: Vec<String> = manifest
        .tasks
        .iter()
        .enumerate()
        .filter(|(i, _)| i % 3 == 1)
        .map(|(_, t)| t.id.clone())
        .collect();
    assert_eq!(mine.len(), 8);
    let mut child = Command::new(env!("CARGO_BIN_EXE_centrode"))
        .args([
            "campaign",
            "run",
            sharded.to_str().unwrap(),
            "--shard",
            "1/3",
            "--quiet",
        ])
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let first = centrode::campaign::result_path(&sharded, &mine[0]);
    loop {
        if first.is_file() {
            break;
        }
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the shard ended ({status}) before its first result");
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let done = mine
        .iter()
        .filter(|id| centrode::campaign::result_path(&sharded, id).is_file())
        .count();
    assert!(
        done >= 1 && done < mine.len(),
        "killed after {done} of {} tasks",
        mine.len()
    );
    // The merge of the unfinished campaign lists what is missing and fails.
    let (ok, _, err) = centrode(&["campaign", "merge", sharded.to_str().unwrap()]);
    assert!(!ok);
    assert!(err.contains("have no result"), "{err}");
    let missing = std::fs::read_to_string(sharded.join("merged/missing.csv")).unwrap();
    assert_eq!(missing.lines().count(), 1 + 24 - done, "{missing}");
    // The shards in the other order, the killed one resumed.
    for shard in ["2/3", "1/3", "0/3"] {
        let (ok, out, err) = centrode(&[
            "campaign",
            "run",
            sharded.to_str().unwrap(),
            "--shard",
            shard,
            "--quiet",
        ]);
        assert!(ok, "{out}{err}");
        if shard == "1/3" {
            assert!(
                out.contains(&format!("{} run, {done} skipped", 8 - done)),
                "{out}"
            );
        }
    }
    for d in [&whole, &sharded] {
        let (ok, out, err) = centrode(&["campaign", "merge", d.to_str().unwrap()]);
        assert!(ok, "{out}{err}");
    }
    // Every result the same bytes, every merged file but the wall times the same bytes.
    let results = |d: &Path| tree(&d.join("results"), &[]);
    assert_eq!(results(&whole).len(), 24);
    assert_eq!(results(&whole), results(&sharded));
    let merged = |d: &Path| tree(&d.join("merged"), &["timing.md", "manifest.json", ".lock"]);
    let (a, b) = (merged(&whole), merged(&sharded));
    assert!(a.len() >= 2 * 2 * 4 + 8, "{:?}", a.keys());
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
    for (name, bytes) in &a {
        assert!(bytes == &b[name], "merged/{name} differs");
    }
    // The summary names both problems and both optimizers at both budgets.
    let summary = String::from_utf8(a["summary.md"].clone()).unwrap();
    assert!(
        summary.contains("24 tasks, 24 merged, 0 missing, 0 rejected"),
        "{summary}"
    );
    assert!(
        summary.contains("## 300 evaluations per run")
            && summary.contains("## 1000 evaluations per run")
    );
}

#[test]
fn a_merge_reports_corrupt_and_foreign_files_and_leftover_temporaries_and_merges_the_rest() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("c.toml");
    std::fs::write(
        &file,
        format!(
            "problems = [\"{}/path_case2.toml\"]\noptimizers = [\"lm\"]\nseeds = [1, 2]\nbudgets = [200]\n",
            problems().display()
        ),
    )
    .unwrap();
    let dir = tmp.path().join("run");
    let d = dir.to_str().unwrap();
    assert!(centrode(&["campaign", "plan", file.to_str().unwrap(), "--out", d]).0);
    assert!(centrode(&["campaign", "run", d, "--quiet"]).0);
    let m = Manifest::load(&dir).unwrap();
    let results = dir.join("results");
    // Task 1's result truncated, a result under the id of the other task, a foreign file
    // and a temporary file of a killed run.
    let second = results.join(format!("{}.json", m.tasks[1].id));
    let text = std::fs::read_to_string(&second).unwrap();
    std::fs::write(&second, &text[..text.len() / 2]).unwrap();
    std::fs::write(results.join("notes.txt"), "mine").unwrap();
    std::fs::write(results.join("0123456789abcdef.json"), &text).unwrap();
    std::fs::write(results.join(format!(".{}.json.tmp999", m.tasks[1].id)), "{").unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_centrode"))
        .args(["campaign", "merge", d])
        .output()
        .unwrap();
    let (out, err) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert!(!o.status.success(), "task 1 has no valid result");
    assert_eq!(
        o.status.code(),
        Some(1),
        "incomplete: status 1 (a bad file gives 2)"
    );
    assert!(
        out.contains(&format!(
            "rejected results/{}.json: not a task result",
            m.tasks[1].id
        )),
        "{out}"
    );
    assert!(
        out.contains("rejected results/notes.txt: not a result file"),
        "{out}"
    );
    assert!(
        out.contains("rejected results/0123456789abcdef.json: no task of this campaign"),
        "{out}"
    );
    assert!(out.contains("1 temporary file(s) of killed runs"), "{out}");
    assert!(
        err.contains("incomplete: 1 of 2 tasks have no result"),
        "{err}"
    );
    let rejected = std::fs::read_to_string(dir.join("merged/rejected.csv")).unwrap();
    assert_eq!(rejected.lines().count(), 4, "{rejected}");
    let summary = std::fs::read_to_string(dir.join("merged/summary.md")).unwrap();
    assert!(
        summary.contains("2 tasks, 1 merged, 1 missing, 3 rejected"),
        "{summary}"
    );
    assert!(
        summary.contains(&m.tasks[1].id),
        "the missing task is listed"
    );
    // A corrupt result is not rerun while it is there (the merge reports it); removed, its
    // task runs again, to the bytes it had.
    std::fs::remove_file(&second).unwrap();
    let (ok, out, _) = centrode(&["campaign", "run", d]);
    assert!(ok && out.contains("1 run, 1 skipped"), "{out}");
    assert_eq!(std::fs::read_to_string(&second).unwrap(), text);
    assert!(
        !results
            .join(format!(".{}.json.tmp999", m.tasks[1].id))
            .exists(),
        "its temporary file is removed"
    );
}

#[test]
fn shards_come_from_k_of_n_or_from_the_job_runners_index_variables() {
    let none = |_: &str| None;
    assert_eq!(Shard::parse("2/5", &none), Ok(Shard { index: 2, count: 5 }));
    for bad in ["5/5", "1/0", "x/2", "3", "auto/x"] {
        assert!(Shard::parse(bad, &none).is_err(), "{bad}");
    }
    assert!(Shard::parse("auto", &none)
        .unwrap_err()
        .contains("SLURM_ARRAY_TASK_ID"));
    let env = |vars: &'static [(&'static str, &'static str)]| {
        move |k: &str| {
            vars.iter()
                .find(|(n, _)| *n == k)
                .map(|(_, v)| v.to_string())
        }
    };
    let slurm = env(&[
        ("SLURM_ARRAY_TASK_ID", "3"),
        ("SLURM_ARRAY_TASK_COUNT", "4"),
    ]);
    assert_eq!(
        Shard::parse("auto", &slurm),
        Ok(Shard { index: 3, count: 4 })
    );
    let slurm_offset = env(&[
        ("SLURM_ARRAY_TASK_ID", "12"),
        ("SLURM_ARRAY_TASK_MIN", "10"),
        ("SLURM_ARRAY_TASK_MAX", "13"),
    ]);
    assert_eq!(
        Shard::parse("auto", &slurm_offset),
        Ok(Shard { index: 2, count: 4 })
    );
    let k8s = env(&[("JOB_COMPLETION_INDEX", "1")]);
    assert!(Shard::parse("auto", &k8s)
        .unwrap_err()
        .contains("CENTRODE_SHARD_COUNT"));
    assert_eq!(
        Shard::parse("auto/3", &k8s),
        Ok(Shard { index: 1, count: 3 })
    );
    let aws = env(&[
        ("AWS_BATCH_JOB_ARRAY_INDEX", "0"),
        ("CENTRODE_SHARD_COUNT", "2"),
    ]);
    assert_eq!(Shard::parse("auto", &aws), Ok(Shard { index: 0, count: 2 }));
    let too_far = env(&[("CENTRODE_SHARD_INDEX", "2"), ("CENTRODE_SHARD_COUNT", "2")]);
    assert!(Shard::parse("auto", &too_far).is_err());
    // Every task in exactly one of N shards.
    for n in 1..5 {
        for i in 0..20 {
            assert_eq!(
                (0..n)
                    .filter(|&k| Shard { index: k, count: n }.holds(i))
                    .count(),
                1
            );
        }
    }
}

#[test]
fn the_slurm_scripts_are_an_array_of_the_shards_and_a_merge_after_them() {
    let tmp = tempfile::tempdir().unwrap();
    let file = small_campaign(tmp.path());
    let dir = tmp.path().join("run");
    assert!(
        centrode(&[
            "campaign",
            "plan",
            file.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap()
        ])
        .0
    );
    let (ok, out, err) = centrode(&["campaign", "slurm", dir.to_str().unwrap()]);
    assert!(ok, "{out}{err}");
    let array = std::fs::read_to_string(dir.join("campaign.sbatch")).unwrap();
    assert!(array.contains("#SBATCH --array=0-2%2\n"), "{array}");
    assert!(
        array.contains("#SBATCH --cpus-per-task=1\n")
            && array.contains("#SBATCH --time=00:10:00\n")
    );
    assert!(array.contains("campaign run") && array.contains("--shard auto"));
    let merge = std::fs::read_to_string(dir.join("merge.sbatch")).unwrap();
    assert!(merge.contains("campaign merge"));
    let submit = std::fs::read_to_string(dir.join("submit.sh")).unwrap();
    assert!(submit.contains("sbatch --parsable campaign.sbatch"));
    assert!(submit.contains("--dependency=afterok:\"$array\" merge.sbatch"));
}

#[test]
fn a_wrong_campaign_file_names_the_entry_and_what_is_wrong() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("c.toml");
    let base = format!(
        "problems = [\"{}/path_case2.toml\"]\n",
        problems().display()
    );
    for (body, message) in [
        (
            "optimizers = [\"lm\"]\nseeds = [1]\nbudgets = [0]\n",
            "budgets: a budget must be at least 1",
        ),
        (
            "optimizers = [\"nope\"]\nseeds = [1]\nbudgets = [10]\n",
            "optimizers: unknown optimizer \"nope\"",
        ),
        (
            "optimizers = [\"lm\"]\nseeds = { from = 5, to = 1 }\nbudgets = [10]\n",
            "seeds: from = 5 is after to = 1",
        ),
        (
            "optimizers = [\"lm\"]\nseeds = [1, 1]\nbudgets = [10]\n",
            "seeds: seed 1 is listed twice",
        ),
        (
            "optimizers = [\"lm\"]\nseeds = [1]\nbudgets = [10]\nthreds = 2\n",
            "unknown field `threds`",
        ),
    ] {
        let e = Campaign::parse(&p, &format!("{base}{body}"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("c.toml") && e.contains(message), "{e}");
    }
    let e = Campaign::parse(
        &p,
        "problems = [\"nothing*.toml\"]\noptimizers = [\"lm\"]\nseeds = [1]\nbudgets = [10]\n",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("problems: \"nothing*.toml\" matches no file"),
        "{e}"
    );
}
