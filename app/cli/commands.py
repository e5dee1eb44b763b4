"""The `bwi` command: its parser (each command group adds its own: app/cli/*.py) and the dispatch to the
command, with what every command shares: input mistakes print `file:line:col: message` lines and exit
2; a wrong argument prints usage and exits 2; Ctrl-C where there is nothing to stop first exits 130.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable

from world.diagnostics import LoadError

EXIT_OK, EXIT_FAILED, EXIT_INVALID, EXIT_INTERRUPTED = 0, 1, 2, 130


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("bwibots")
    except PackageNotFoundError:  # run from a checkout that was never installed
        return "unknown (not installed)"


def parser() -> argparse.ArgumentParser:
    from app.cli import data, fleet, lab, language, maps, run, sim, sweep, trees, view, world

    p = argparse.ArgumentParser(prog="bwi", description="bwibots: building-wide service robots.")
    p.add_argument("--version", action="version", version=f"bwi {_version()}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    run.add_parser(sub)
    trees.add_parsers(sub)
    world.add_parser(sub)
    lab.add_parsers(sub)
    data.add_parser(sub)
    language.add_parser(sub)
    sweep.add_parsers(sub)
    sim.add_parser(sub)
    maps.add_parser(sub)
    view.add_view_command(sub)
    fleet.add_parser(sub)
    return p


def _handler(command: str) -> Callable[[argparse.Namespace], int]:
    from app.cli import data, fleet, lab, language, maps, run, sim, sweep, trees, view, world

    return {"run": run.run_command, "validate": trees.validate, "skills": trees.skills, "schema": trees.schema,
            "replay": trees.replay, "render": trees.render, "convert": trees.convert, "world": world.world,
            "data": data.data, "examples": lab.examples, "new": lab.new, "sim": sim.sim, "view": view.view,
            "map": maps.map_command, "fleet": fleet.fleet, "understand": language.understand, "chat": language.chat,
            "lexicon": language.lexicon, "sweep": sweep.sweep, "sweep-report": sweep.report}[command]


def main(argv: list[str] | None = None) -> int:
    try:
        return _main(argv)
    except KeyboardInterrupt:  # Ctrl-C where there is nothing to stop first (bwi chat, understand, the parser ...)
        print("\nbwi: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


def _main(argv: list[str] | None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:2] == ["sweep", "report"]:  # a command of its own, under the name people look for
        argv[:2] = ["sweep-report"]
    top = parser()
    args, unknown = top.parse_known_args(argv)
    if unknown:  # said with the usage of the command that was given them, not bwi's
        _innermost(top, args).error(f"unrecognized arguments: {' '.join(unknown)}")
    try:
        return _handler(args.command)(args)
    except LoadError as exc:
        for d in exc.diagnostics:
            print(d, file=sys.stderr)
        return EXIT_INVALID
    except ImportError as exc:
        if not _skills_failed(exc):
            raise
        print(f"bwi: {exc}", file=sys.stderr)
        return EXIT_INVALID
    except BrokenPipeError:  # `bwi examples | head`: the reader has gone
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK
    except OSError as exc:  # an output path that cannot be written, say
        print(f"bwi {args.command}: {exc.strerror or exc}: {exc.filename or ''}", file=sys.stderr)
        return EXIT_INVALID


def _innermost(top: argparse.ArgumentParser, args: argparse.Namespace) -> argparse.ArgumentParser:
    """The (sub)command's own parser: `bwi fleet robot` -> the parser of `fleet robot`."""
    here = top
    while True:
        chosen = [a for a in here._actions if isinstance(a, argparse._SubParsersAction)]  # noqa: SLF001
        name = getattr(args, chosen[0].dest, None) if chosen else None
        if name not in (chosen[0].choices if chosen else {}):
            return here
        here = chosen[0].choices[name]


def _skills_failed(exc: ImportError) -> bool:
    """Whether `exc` is a package's skills failing to import (skills.base.PluginError). Looked up, not
    imported: importing skills imports every skill (numba, scipy, ...), a second of each `bwi` command's
    start, and a PluginError can only come from skills that were imported."""
    base = sys.modules.get("skills.base")
    return base is not None and isinstance(exc, base.PluginError)


def entry() -> None:
    """Console-script entry point."""
    sys.exit(main())
