"""`bwi understand`, `bwi chat` and `bwi lexicon`: commands in natural language, from the terminal.

    bwi understand --building default "bring some java to bob"      # one JSON object
    bwi understand --building default --json - < commands.txt        # one JSON object per line
    bwi chat --building default                                     # the dialog, learning from it
    bwi lexicon show | reset                                        # what conversations taught

The learned lexicon is `<data>/learned/lexicon.json` (bwi data says where), or in `--lexicon DIR`.
A corrupt one is reported with its file name and the bootstrap lexicon is used.

`bwi understand -` reads one command per line on stdin and writes one JSON object per line, flushed,
in one process: the lexicon, parser and grounder are built once, and each line is understood by a
fresh dialog (dialog.language.understanding). An empty (or blank) line gets `{"line": N, "error":
"an empty line: no command"}`, so the Nth object out is always the Nth line's; a line longer than
MAX_TEXT characters is read in part, and its object says so in "note".
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

EXIT_OK, EXIT_INVALID = 0, 2
EMPTY_LINE = "an empty line: no command"


def add_parser(sub: argparse._SubParsersAction) -> None:
    for name, help_text in (("understand", "parse and ground one command; print the goal or the question"),
                            ("chat", "talk with the robot in the terminal; it learns from what it got right")):
        command = sub.add_parser(name, help=help_text)
        command.add_argument("--building", default="default", help="building (default: the built-in one)")
        command.add_argument("--people", metavar="FILE", help="a people and items file for it")
        command.add_argument("--lexicon", metavar="DIR", help="learned lexicon folder (default: <data>/learned)")
        command.add_argument("--corpus", metavar="DIR", help="the dialog study's folder (grounded_dialog_agent): its "
                             "objects' looks ground descriptions of them ('the yellow can') in the study's building "
                             "(scripts/study_building.py); trained once, about 15 s")
        if name == "understand":
            command.add_argument("text", help="what the person said or typed ('-': one command per line "
                                              "on stdin, one JSON object per line out)")
            command.add_argument("--json", action="store_true", help="(the output is always JSON)")
    lexicon = sub.add_parser("lexicon", help="the lexicon learned from conversations: show or reset it")
    lexicon.add_argument("action", choices=["show", "reset"])
    lexicon.add_argument("--lexicon", metavar="DIR", help="learned lexicon folder (default: <data>/learned)")


def lexicon_path(folder: str | None) -> Path:
    from dialog.language.learning import lexicon_file
    from world.storage import data_dir

    return lexicon_file(folder, data_dir())


def _learned(folder: str | None):
    from dialog.language.learning import load_kept

    path = lexicon_path(folder)
    learned, problem = load_kept(path)
    if problem:
        print(f"bwi: {problem}", file=sys.stderr)
    return learned, path


def _building(args: argparse.Namespace):
    from world.loader import load_building

    building = load_building(args.building)
    if args.people:
        from world.people_file import with_people

        building = with_people(building, args.people)
    return building


def _looks(args: argparse.Namespace):
    """The study's objects' looks (dialog.language.looks) with --corpus, else None."""
    if not args.corpus:
        return None
    from dialog.language.corpus import CorpusError, study_folder
    from dialog.language.looks import study_looks
    from world.datasets import locate

    try:
        return study_looks(study_folder(args.corpus, ("www", "ispy_setting")), locate("ispy"))
    except CorpusError as exc:
        print(f"bwi: --corpus {exc}", file=sys.stderr)
        raise SystemExit(EXIT_INVALID) from None


def understand(args: argparse.Namespace) -> int:
    from dialog.language.learning import Learner
    from dialog.language.understanding import understand as understood

    if not args.text.strip():  # an input mistake, as an empty line of `-` is
        print(f"bwi understand: {EMPTY_LINE}", file=sys.stderr)
        return EXIT_INVALID
    building = _building(args)
    looks = _looks(args)
    if args.lexicon and not Path(args.lexicon).is_dir():  # a mistyped folder would silently leave out what was learned
        print(f"bwi: --lexicon {args.lexicon}: no such folder; nothing learned is used", file=sys.stderr)
    learned, _ = _learned(args.lexicon)
    learner = Learner(building, learned)
    if args.text != "-":
        print(json.dumps(understood(learner, args.text, looks).as_json()))
        return EXIT_OK
    if hasattr(sys.stdin, "reconfigure"):  # bytes that are not UTF-8 are words nobody knows, not a crash
        sys.stdin.reconfigure(errors="replace")
    for number, line in enumerate(sys.stdin, start=1):
        text = line.rstrip("\r\n")
        out = {"line": number, "error": EMPTY_LINE} if not text.strip() else understood(learner, text, looks).as_json()
        print(json.dumps(out), flush=True)
    return EXIT_OK


def chat(args: argparse.Namespace) -> int:
    from dialog.language.agent import DialogAgent
    from dialog.language.learning import Learner, save
    from dialog.language.understanding import MAX_TEXT

    building = _building(args)
    looks = _looks(args)
    learned, path = _learned(args.lexicon)
    learner = Learner(building, learned)
    print(f"Talking with the robot in {building.name} (Ctrl-D ends).")
    while True:
        agent = DialogAgent(learner.parser, learner.grounder, looks=looks)
        print(f"robot: {agent.start()}")
        reply = None
        while reply is None or not reply.done:
            try:
                text = input("you: ")
            except EOFError:
                print()
                return EXIT_OK
            reply = agent.hear(text[:MAX_TEXT])
            print(f"robot: {reply.text}")
        if reply.goal is None:
            continue
        try:
            answer = input("robot: Was that what you wanted? (yes/no) you: ")
        except EOFError:
            return EXIT_OK
        if answer.strip().lower() in ("yes", "y", "yeah", "yep", "sure"):
            added = learner.learn(agent.conversation, reply.goal)
            save(path, learner.learned)
            if added:
                print(f"robot: I learned {', '.join(e.word.replace('_', ' ') for e in added)}.")


def lexicon(args: argparse.Namespace) -> int:
    path = lexicon_path(args.lexicon)
    if args.action == "reset":
        existed = path.exists()
        path.unlink(missing_ok=True)
        print(f"removed {path}" if existed else f"nothing learned yet ({path})")
        return EXIT_OK
    learned, _ = _learned(args.lexicon)
    print(f"{path}: version {learned.version}, {len(learned.entries)} learned entries, "
          f"{len(learned.pairs)} training pairs, {len(learned.weights)} weights")
    for entry in learned.entries:
        print(f"  {entry.word.replace('_', ' ')} => {entry.category} {{{entry.meaning}}}")
    return EXIT_OK
