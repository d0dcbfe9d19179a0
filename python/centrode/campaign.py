"""Campaigns from Python: the manifest and results of a campaign folder, and its tasks run one
by one (from a notebook, a process pool or Dask), the same files ``centrode campaign`` reads
and writes.

A campaign folder holds ``manifest.json`` (``centrode campaign plan FILE --out DIR`` or
:meth:`Campaign.plan`), ``results/<task id>.json`` (one per finished task, written
atomically) and ``timings/<task id>.json`` (its wall time). ``centrode campaign merge DIR``
turns the results into tables and plots.
"""

import json
import os

from . import _centrode


class Campaign:
    """A planned campaign folder.

    ``tasks`` and ``problems`` are the manifest's lists of dicts (a task: ``id``,
    ``problem`` (an index into ``problems``), ``optimizer``, ``seed``, ``budget``);
    ``optimizers``, ``seeds``, ``budgets`` and ``threads`` its settings.
    """

    def __init__(self, path):
        self.path = os.fspath(path)
        manifest = os.path.join(self.path, "manifest.json")
        try:
            with open(manifest, encoding="utf-8") as f:
                self.manifest = json.load(f)
        except FileNotFoundError:
            raise _centrode.CentrodeError(
                f"{manifest}: no such file (plan the campaign first: "
                "centrode campaign plan FILE --out DIR, or Campaign.plan)"
            ) from None
        except json.JSONDecodeError as e:
            raise _centrode.CentrodeError(f"{manifest}: not a campaign manifest: {e}") from None
        for key in ("tasks", "problems", "optimizers", "seeds", "budgets", "threads"):
            if key not in self.manifest:
                raise _centrode.CentrodeError(f"{manifest}: not a campaign manifest (no {key!r})")

    @classmethod
    def plan(cls, file, out):
        """Plans the campaign file ``file`` into the folder ``out`` and opens it."""
        _centrode._campaign_plan(os.fspath(file), os.fspath(out))
        return cls(out)

    tasks = property(lambda self: self.manifest["tasks"])
    problems = property(lambda self: self.manifest["problems"])
    optimizers = property(lambda self: self.manifest["optimizers"])
    seeds = property(lambda self: self.manifest["seeds"])
    budgets = property(lambda self: self.manifest["budgets"])
    threads = property(lambda self: self.manifest["threads"])

    def __len__(self):
        return len(self.tasks)

    def __repr__(self):
        return (
            f"Campaign({self.path!r}: {len(self.tasks)} tasks, {len(self.results())} with results)"
        )

    def shard(self, index, count):
        """The tasks of shard ``index`` of ``count`` (task i is shard i % count's), as
        ``centrode campaign run --shard index/count`` runs them."""
        if not (isinstance(count, int) and count >= 1 and isinstance(index, int)):
            raise ValueError(f"shard {index}/{count}: index and count must be integers, count >= 1")
        if not 0 <= index < count:
            raise ValueError(f"shard {index}/{count}: the index must be from 0 to {count - 1}")
        return [t for i, t in enumerate(self.tasks) if i % count == index]

    def _task(self, task):
        if isinstance(task, dict):
            task = task["id"]
        for t in self.tasks:
            if t["id"] == task:
                return t
        raise KeyError(f"no task {task!r} in {self.path}")

    def result(self, task):
        """The result of ``task`` (a task dict or id) as a dict, or None where it has none
        yet; a result file that is not valid JSON raises CentrodeError."""
        t = self._task(task)
        path = os.path.join(self.path, "results", t["id"] + ".json")
        try:
            with open(path, encoding="utf-8") as f:
                r = json.load(f)
        except FileNotFoundError:
            return None
        except json.JSONDecodeError as e:
            raise _centrode.CentrodeError(f"{path}: not a task result: {e}") from None
        if r.get("id") != t["id"]:
            raise _centrode.CentrodeError(f"{path}: holds the result of task {r.get('id')!r}")
        return r

    def results(self):
        """Every task's result that exists: {task id: result dict}, in manifest order."""
        out = {}
        for t in self.tasks:
            r = self.result(t)
            if r is not None:
                out[t["id"]] = r
        return out

    def missing(self):
        """The tasks without a result, in manifest order."""
        return [t for t in self.tasks if self.result(t) is None]

    def run(self, task):
        """Runs ``task`` (a task dict or id) unless its result exists, and returns the result
        dict; Ctrl-C stops it (KeyboardInterrupt; nothing is written). Tasks are independent:
        run them in any order, in any process."""
        t = self._task(task)
        done = self.result(t)
        if done is not None:
            return done
        return json.loads(_centrode._campaign_run_task(self.path, t["id"]))

    def rows(self):
        """One flat dict per result (problem name, optimizer, seed, budget, best, evaluations,
        gradient_evaluations, stop, feasible, id), for ``pandas.DataFrame(campaign.rows())``."""
        out = []
        for t in self.tasks:
            r = self.result(t)
            if r is None:
                continue
            best = r["best"]
            out.append(
                {
                    "problem": self.problems[t["problem"]]["name"],
                    "optimizer": t["optimizer"],
                    "seed": t["seed"],
                    "budget": t["budget"],
                    "best": float("inf") if best is None else best,
                    "evaluations": r["evaluations"],
                    "gradient_evaluations": r["gradient_evaluations"],
                    "stop": r["stop"],
                    "feasible": r["feasible"],
                    "id": t["id"],
                }
            )
        return out
