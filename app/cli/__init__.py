"""The `bwi` command line: `commands` is the parser and the dispatch, and each command group has a module
of its own (`run`, `trees`: validate, convert, skills, schema, replay, render; `world`, `data`, `lab`:
examples and new; `sim`, `view`, `fleet`, `sweep`, `language`); `interrupt` turns Ctrl-C into a stop request.

The top room of app: it may import every other room (run, trees, view, fleet, sweep) and nothing imports it.
`main` and `entry` (the console script) are here for `from app.cli import main`.
"""

from app.cli.commands import EXIT_FAILED, EXIT_INTERRUPTED, EXIT_INVALID, EXIT_OK, entry, main

__all__ = ["EXIT_FAILED", "EXIT_INTERRUPTED", "EXIT_INVALID", "EXIT_OK", "entry", "main"]
