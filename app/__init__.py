"""bwibots' application, in rooms (README: Layout): `cli` (the `bwi` command) on top; `fleet`, `view` and
`sweep`; `run` (a mission in motion); `trees` (from text to a py_trees tree) at the bottom. Imports point
down (tests/test_layout.py): cli -> fleet -> view -> run -> trees, and cli -> sweep -> run. `testing` is
what tests import.
"""
