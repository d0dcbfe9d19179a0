"""centrode.Campaign: the manifest and results of a campaign folder, tasks run from Python
(also from a process pool) to the same bytes as the command line's shards."""

import concurrent.futures
import os
import pathlib
import subprocess

import pytest

import centrode

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = os.environ.get("CENTRODE_BIN", str(ROOT / "target" / "release" / "centrode"))


def campaign_file(tmp_path):
    f = tmp_path / "campaign.toml"
    f.write_text(
        f'problems = ["{ROOT}/problems/path_case2.toml"]\n'
        'optimizers = ["lm", "de"]\nseeds = { from = 1, to = 3 }\nbudgets = [200]\n'
    )
    return f


def run_task(args):
    path, task_id = args
    return centrode.Campaign(path).run(task_id)["id"]


def test_tasks_run_from_python_and_a_process_pool_write_the_bytes_of_the_command_line(tmp_path):
    f = campaign_file(tmp_path)
    py = centrode.Campaign.plan(f, tmp_path / "py")
    subprocess.run([BIN, "campaign", "plan", str(f), "--out", str(tmp_path / "cli")], check=True)
    cli = centrode.Campaign(tmp_path / "cli")
    assert [t["id"] for t in py.tasks] == [t["id"] for t in cli.tasks]
    assert len(py) == 6 and py.optimizers == ["lm", "de"] and py.seeds == [1, 2, 3]
    assert py.missing() == py.tasks and py.results() == {}
    # Shard 0 of 2 from this process, shard 1 of 2 from a pool of two processes.
    for t in py.shard(0, 2):
        assert py.run(t)["id"] == t["id"]
    assert len(py.missing()) == 3
    with concurrent.futures.ProcessPoolExecutor(2) as pool:
        ids = list(pool.map(run_task, [(py.path, t["id"]) for t in py.shard(1, 2)]))
    assert ids == [t["id"] for t in py.shard(1, 2)]
    assert py.missing() == []
    subprocess.run([BIN, "campaign", "run", str(tmp_path / "cli"), "--quiet"], check=True)
    for t in py.tasks:
        a = (tmp_path / "py" / "results" / (t["id"] + ".json")).read_bytes()
        b = (tmp_path / "cli" / "results" / (t["id"] + ".json")).read_bytes()
        assert a == b, t
    # A task with a result is not run again: the same dict.
    first = py.tasks[0]
    assert py.run(first) == py.result(first)
    rows = py.rows()
    assert len(rows) == 6
    assert {r["optimizer"] for r in rows} == {"lm", "de"}
    assert all(r["problem"] == "path_case2" and r["budget"] == 200 for r in rows)
    assert all(r["evaluations"] <= 200 for r in rows)
    # The merge of the Python-run folder is the command line's.
    for d in ("py", "cli"):
        subprocess.run([BIN, "campaign", "merge", str(tmp_path / d)], check=True, stdout=subprocess.DEVNULL)
    a = (tmp_path / "py" / "merged" / "summary.csv").read_bytes()
    b = (tmp_path / "cli" / "merged" / "summary.csv").read_bytes()
    assert a == b


def test_a_missing_or_corrupt_campaign_raises_a_clear_error(tmp_path):
    with pytest.raises(centrode.CentrodeError, match="plan the campaign first"):
        centrode.Campaign(tmp_path)
    f = campaign_file(tmp_path)
    c = centrode.Campaign.plan(f, tmp_path / "c")
    with pytest.raises(KeyError, match="no task"):
        c.run("0000000000000000")
    with pytest.raises(ValueError, match="from 0 to 1"):
        c.shard(2, 2)
    t = c.tasks[0]
    (tmp_path / "c" / "results").mkdir()
    (tmp_path / "c" / "results" / (t["id"] + ".json")).write_text("{")
    with pytest.raises(centrode.CentrodeError, match="not a task result"):
        c.result(t)
    bad = tmp_path / "bad.toml"
    bad.write_text('problems = []\noptimizers = ["lm"]\nseeds = [1]\nbudgets = [1]\n')
    with pytest.raises(centrode.CentrodeError, match="problems: lists no problem file"):
        centrode.Campaign.plan(bad, tmp_path / "bad")
