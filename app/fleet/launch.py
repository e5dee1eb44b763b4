"""`bwi fleet ...` as a process of its own (the benchmark and the tests start fleets as a user does):
returned once it says it is under way, its output read on a thread so that no pipe ever fills and
stalls it, stopped by its pid (SIGTERM, then SIGKILL if it lingers)."""

from __future__ import annotations

import signal
import subprocess
import sys
import threading
from dataclasses import dataclass, field
from pathlib import Path

PROJECT = Path(__file__).resolve().parents[2]


@dataclass
class Started:
    process: subprocess.Popen
    output: list[str] = field(default_factory=list)

    def stop(self, grace: float = 30.0) -> int:
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(grace)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        return self.process.returncode


def start(*args: str) -> Started:
    """`bwi fleet ARGS`, once its first line says Ctrl-C stops it; raises RuntimeError otherwise."""
    process = subprocess.Popen([sys.executable, "-m", "app", "fleet", *args], cwd=PROJECT, stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True)
    assert process.stdout is not None
    first = process.stdout.readline()
    if "Ctrl-C stops" not in first:
        process.kill()
        raise RuntimeError(f"bwi fleet {' '.join(args)} did not start: {first}{process.stdout.read()}")
    started = Started(process, [first])
    threading.Thread(target=lambda: started.output.extend(process.stdout), daemon=True).start()
    return started
