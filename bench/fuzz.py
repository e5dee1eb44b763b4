"""Fuzzing every network surface against its real server, for minutes: what an attacker could send to
the fleet's broker (MQTT topics and payloads, with the submit role's and a robot's credentials), to
the view's web server (websocket messages, HTTP paths, query strings and Host headers) and on the
ROS graph (dialog JSON and sensor messages to a robot over a real rosmaster; move_base_simple/goal
and move_base/make_plan to a served robot's move_base), while a robot behind each is doing its job.

Each surface is tests/security/fuzz_<surface>.py (the Surface protocol of tests/security/fuzzing.py):
its real server and robot are started once, then hypothesis generates messages for the surface's
share of `--minutes`, in `--slices` equal slices (a slice's rate is one sample of the spread; a
slice ends at the first round of 100 messages past its time, and `seconds` is the time it took,
the server's start and stop not counted). Generation only: nothing is shrunk or replayed.

- tried: messages sent; taken: those not dropped (well-formed and allowed); crashes: the server
  stopped answering or the robot's tick raised (goal 0);
  dropped: messages refused with a logged reason; unexplained: dropped with no reason logged, or
  taken when they should have been refused (goal 0); ticks_lost: ticks the robot should have done
  under fuzz and did not (goal 0); per_second: messages per second, median and spread (min, max)
  over the slices. What each surface counts as a tick and a crash is in its module's docstring.

    python bench/fuzz.py [--minutes 3] [--surfaces fleet view ros] [--slices 5] [--seed 0] [--json FILE]

JSON: surfaces {name: {tried, taken, crashes, dropped, unexplained, ticks_lost, seconds, per_second_median,
per_second_spread}}, and tried, crashes, dropped, unexplained, ticks_lost for all surfaces together.
"""

from __future__ import annotations

import argparse
import importlib
import json
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.security.fuzzing import Tally, fuzz  # noqa: E402

SURFACES = {"fleet": "FleetSurface", "view": "ViewSurface", "ros": "RosSurface"}
TOTALS = ("tried", "crashes", "dropped", "unexplained", "ticks_lost")


def surface_of(name: str):
    return getattr(importlib.import_module(f"tests.security.fuzz_{name}"), SURFACES[name])()


def run_surface(name: str, seconds: float, slices: int, seed: int) -> dict:
    rates: list[float] = []
    with surface_of(name) as surface:
        tried, spent = 0, 0.0
        for number in range(slices):
            tally: Tally = fuzz(surface, seconds=seconds / slices, seed=seed + 1000 * number)
            rates.append((tally.tried - tried) / max(tally.seconds, 1e-9))
            tried, spent = tally.tried, spent + tally.seconds
    return {"tried": tally.tried, "taken": tally.tried - tally.dropped, "crashes": tally.crashes,
            "dropped": tally.dropped, "unexplained": tally.unexplained, "ticks_lost": tally.ticks_lost,
            "seconds": round(spent, 1),
            "per_second_median": round(statistics.median(rates), 1),
            "per_second_spread": [round(min(rates), 1), round(max(rates), 1)]}


def table(results: dict[str, dict]) -> str:
    rows = [f"{'surface':8} {'tried':>8} {'taken':>8} {'crashes':>8} {'dropped':>8} {'unexplained':>11} "
            f"{'ticks lost':>10} {'msg/s median':>13} {'spread':>14}"]
    for name, r in results.items():
        spread = f"{r['per_second_spread'][0]:g}-{r['per_second_spread'][1]:g}"
        rows.append(f"{name:8} {r['tried']:8d} {r['taken']:8d} {r['crashes']:8d} {r['dropped']:8d} "
                    f"{r['unexplained']:11d} {r['ticks_lost']:10d} {r['per_second_median']:13g} {spread:>14}")
    return "\n".join(rows)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--minutes", type=float, default=3.0, help="for all surfaces together (default 3)")
    parser.add_argument("--surfaces", nargs="+", choices=sorted(SURFACES), default=list(SURFACES))
    parser.add_argument("--slices", type=int, default=5, help="samples of the rate per surface (default 5)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", type=Path, help="write the figures here")
    args = parser.parse_args(argv)
    if args.minutes <= 0 or args.slices < 1:
        parser.error("--minutes must be > 0 and --slices >= 1")
    share = 60 * args.minutes / len(args.surfaces)
    results = {}
    for name in args.surfaces:
        results[name] = run_surface(name, share, args.slices, args.seed)
        print(f"{name}: {results[name]['tried']} messages in {results[name]['seconds']:g} s", file=sys.stderr,
              flush=True)
    figures = {"surfaces": results, **{key: sum(r[key] for r in results.values()) for key in TOTALS}}
    print(table(results))
    print(f"\nall: tried {figures['tried']}, crashes {figures['crashes']} (goal 0), dropped with a reason "
          f"{figures['dropped']}, unexplained {figures['unexplained']} (goal 0), ticks lost {figures['ticks_lost']} "
          "(goal 0)")
    if args.json:
        args.json.write_text(json.dumps(figures, indent=1) + "\n")
    return 1 if figures["crashes"] or figures["ticks_lost"] or figures["unexplained"] else 0


if __name__ == "__main__":
    sys.exit(main())
