"""A mission in motion: the mission file (`mission`, `robots`, `beliefs`: what the robot is told and how the
simulated world differs), the runner and its tick loop (`runner`, `lifecycle`, `blackboard_space`), the
journal a run can resume from, the trace and its reader, the summary and the status line (`summary`,
`progress`), and what a run writes besides (`mcap_log`, `people_log`, `route_plot`); `examples` finds the
missions bwibots ships by name.

Inside app it imports only `app.trees` (a mission's tree is loaded and built there); view, fleet, sweep and
cli build on it. Below app it composes skills, dialog, perception, world and hal onto a robot.
"""
