"""A sweep's folder: what the sweep is, one file per run written as the run ends, and the table.

    results/
      sweep.json              the sweep (mission, seeds, grid, set): --resume checks it is the same
      runs/<key>.json         one run: its seed and parameters, done or failed, its summary or error
      runs/<key>.trace.jsonl  its trace, with --trace
      results.jsonl           every run, in the sweep's order (the whole summaries)
      results.csv             the same, one flat row per run, for a spreadsheet or pandas

Each file is written atomically, so a sweep killed at any moment leaves whole files: the runs that
finished are kept, and `--resume` runs the rest (and those that crashed twice).
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path
from typing import Any

from app.run.mission import COMMAND_LINE
from app.sweep.plan import Run, Sweep
from app.sweep.pool import Outcome
from world.diagnostics import Diagnostic, LoadError
from world.storage import save_json, write_atomically

FORMAT = 1
SUMMARY_COLUMNS = ("outcome", "reason", "ticks", "mission_seconds", "distance_m", "replans", "questions",
                   "actions", "failed_actions", "people_seen", "wall_seconds")


class SweepFolder:
    def __init__(self, path: Path):
        self.path = Path(path)
        self.runs = self.path / "runs"

    @staticmethod
    def open(path: str | Path, sweep: Sweep, resume: bool) -> SweepFolder:
        """The folder for `sweep`: new, or this sweep's own with --resume. Raise LoadError otherwise.
        Nothing is written until `begin`."""
        folder = SweepFolder(Path(path))
        marker = folder.path / "sweep.json"
        if marker.exists():
            stored = _stored_sweep(marker)
            if stored != sweep:
                differs = [k for k, v in sweep.as_dict().items() if stored.as_dict().get(k) != v]
                raise _refused(f"--out {path} holds another sweep (it differs in {', '.join(differs)}); "
                               f"choose another folder")
            if not resume:
                done = len(folder.done())
                raise _refused(f"--out {path} already holds this sweep ({done} runs done); "
                               f"add --resume to run the rest")
        elif folder.path.exists() and any(folder.path.iterdir()):
            raise _refused(f"--out {path} is not empty and holds no sweep; choose another folder")
        return folder

    def begin(self, sweep: Sweep) -> None:
        """Make the folder this sweep's (once its workers are there: a cluster that does not answer
        leaves no folder behind)."""
        if not (self.path / "sweep.json").exists():
            save_json(self.path / "sweep.json", {"format": FORMAT, "sweep": sweep.as_dict()})
        self.runs.mkdir(parents=True, exist_ok=True)

    def records(self) -> dict[str, dict[str, Any]]:
        """Every run on record, done or failed, by key."""
        records = {}
        for file in sorted(self.runs.glob("*.json")) if self.runs.exists() else []:
            try:
                record = json.loads(file.read_text(encoding="utf-8"))
            except (OSError, ValueError):
                continue  # not ours, or damaged by hand: the run is run again
            if isinstance(record, dict) and record.get("status") in ("done", "failed"):
                records[file.stem] = record
        return records

    def done(self) -> dict[str, dict[str, Any]]:
        """The runs that finished (their mission ran to an end, whatever its outcome), by key."""
        return {k: r for k, r in self.records().items() if r["status"] == "done"}

    def save(self, run: Run, outcome: Outcome) -> dict[str, Any]:
        result = outcome.value or {}
        record = {"index": run.index, "key": run.key, "seed": run.seed, "params": run.params,
                  "status": "done" if outcome.ok else "failed", "attempts": outcome.attempts,
                  "seconds": round(outcome.seconds, 3), "worker": outcome.worker, "error": outcome.error,
                  "summary": result.get("summary")}
        if result.get("trace") is not None:
            write_atomically(self.runs / f"{run.key}.trace.jsonl", result["trace"])
        save_json(self.runs / f"{run.key}.json", record)
        return record

    def write_table(self, runs: list[Run]) -> list[dict[str, Any]]:
        """results.jsonl and results.csv from every run on record, in the sweep's order; those rows."""
        records = self.records()
        rows = [records[r.key] for r in runs if r.key in records]
        write_atomically(self.path / "results.jsonl", "".join(json.dumps(r, sort_keys=True) + "\n" for r in rows))
        params = list(runs[0].params) if runs else []
        out = io.StringIO()
        writer = csv.writer(out)
        writer.writerow(["index", "seed", *params, "status", *SUMMARY_COLUMNS, "attempts", "error"])
        for r in rows:
            flat = flatten(r.get("summary") or {})
            writer.writerow([r["index"], r["seed"], *(r["params"].get(p) for p in params), r["status"],
                             *(flat.get(c, "") for c in SUMMARY_COLUMNS), r["attempts"], r["error"]])
        write_atomically(self.path / "results.csv", out.getvalue())
        return rows

def flatten(summary: dict[str, Any]) -> dict[str, Any]:
    """A run's summary as one row: numbers as they are, lists by their length."""
    return {**{k: v for k, v in summary.items() if not isinstance(v, list | dict)},
            "questions": len(summary.get("questions", [])), "actions": len(summary.get("actions", [])),
            "failed_actions": len(summary.get("failed", []))}


def read_results(path: str | Path) -> list[dict[str, Any]]:
    """The runs of a sweep's folder, for `bwi sweep report`. Raise LoadError if it is not one."""
    folder = Path(path)
    table = folder / "results.jsonl"
    if not (folder / "sweep.json").exists() or not table.exists():
        raise _refused(f"{path} is not a sweep's folder (no sweep.json and results.jsonl)")
    rows = []
    for n, line in enumerate(table.read_text(encoding="utf-8").splitlines(), 1):
        try:
            rows.append(json.loads(line))
        except ValueError as exc:
            raise LoadError([Diagnostic(str(table), n, 1, f"not a JSON line: {exc}")]) from None
    return rows


def _stored_sweep(marker: Path) -> Sweep:
    try:
        data = json.loads(marker.read_text(encoding="utf-8"))
        return Sweep.from_dict(data["sweep"])
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise LoadError([Diagnostic(str(marker), 1, 1, f"not a sweep's description: {exc}")]) from None


def _refused(message: str) -> LoadError:
    return LoadError([Diagnostic(COMMAND_LINE, 1, 1, message)])
