"""Running a mission many times: seeds x buildings x parameters, on Ray, from one laptop to a cluster.

- `plan`: what a sweep is (the mission, its seeds, its grid) and the runs it expands to, checked
  before anything is launched.
- `pool`: where independent jobs run: in this process one after another, or on Ray workers, each
  job retried once if it crashes. The benchmarks use it too.
- `mission_run`: one run, as a worker carries it out: the same mission `bwi run` would run.
- `store`: the sweep's folder: one file per run, written as each run ends, and the table of all.
- `report`: means and 95% confidence intervals by parameter, and their plots.

Imports of app: `app.run` (each run is the mission `bwi run` would run) and `app.trees`; only cli builds
on it.
"""
