"""Speech: text to speech with Festival (`text2wave`) or espeak-ng, speech to text with pocketsphinx
and a JSGF grammar built from the domain's words, giving n-best hypotheses with scores.

The Debian packages (festival, festvox-kallpc16k, espeak-ng) come from scripts/install-debian.sh;
pocketsphinx from PyPI ships its English acoustic model and dictionary. `available()` says what
is missing, so callers (and tests) can say why they cannot speak.
"""

from __future__ import annotations

import math
import re
import shutil
import subprocess
import tempfile
import wave
from collections.abc import Callable, Iterable
from pathlib import Path

from hal.interfaces import Hypothesis

SAMPLE_RATE = 16000
DIGITS = ("oh", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine")


class SpeechError(RuntimeError):
    """Speech cannot be made or heard here (a program or package is missing, or it failed)."""


def available() -> str:
    """'' when text to speech and recognition both work here, else what is missing."""
    missing = []
    if shutil.which("text2wave") is None and shutil.which("espeak-ng") is None:
        missing.append("festival or espeak-ng (bash scripts/install-debian.sh)")
    try:
        import pocketsphinx  # noqa: F401
    except ImportError:
        missing.append("pocketsphinx (pip install pocketsphinx)")
    return ", ".join(missing)


def spoken(name: str) -> str:
    """How a name is said: l1_101 -> 'l one one oh one', dan -> 'dan'."""
    words = []
    for part in re.split(r"[_\s]+", name.lower()):
        for piece in re.findall(r"[a-z]+|\d", part):
            words.append(DIGITS[int(piece)] if piece.isdigit() else piece)
    return " ".join(words)


def synthesize(text: str) -> bytes:
    """16 kHz mono 16-bit PCM of `text`, by Festival if it is here, else espeak-ng."""
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "speech.wav"
        if shutil.which("text2wave"):
            command = ["text2wave", "-F", str(SAMPLE_RATE), "-o", str(out)]
            run = subprocess.run(command, input=text.encode(), capture_output=True, timeout=60)
        elif shutil.which("espeak-ng"):
            raw = Path(folder) / "raw.wav"
            run = subprocess.run(["espeak-ng", "-w", str(raw), text], capture_output=True, timeout=60)
            if run.returncode == 0:
                run = subprocess.run(["sox", str(raw), "-r", str(SAMPLE_RATE), "-c", "1", "-b", "16", str(out)],
                                     capture_output=True, timeout=60)
        else:
            raise SpeechError("no text to speech here: " + available())
        if run.returncode != 0 or not out.exists():
            raise SpeechError(f"text to speech failed: {run.stderr.decode(errors='replace').strip()}")
        with wave.open(str(out)) as w:
            if w.getframerate() != SAMPLE_RATE or w.getnchannels() != 1:
                raise SpeechError(f"text to speech made {w.getframerate()} Hz x {w.getnchannels()} channels")
            return w.readframes(w.getnframes())


def grammar(items: Iterable[str], people: Iterable[str], rooms: Iterable[str],
            known: Callable[[str], bool] = lambda word: True) -> str:
    """A JSGF grammar for requests and answers in this domain (names with a word the recognizer's
    dictionary does not have are left out: they could not be heard anyway)."""
    def alternatives(names: Iterable[str]) -> str:
        sayable = sorted({spoken(n) for n in names if all(known(w) for w in spoken(n).split())})
        return " | ".join(sayable) or "<VOID>"

    return ("#JSGF V1.0;\ngrammar bwibots;\n"
            "public <utterance> = <request> | <item> | <person> | <room> | yes | no;\n"
            "<request> = [please] bring [a | some] <item> to <person> [in <room>];\n"
            f"<item> = {alternatives(items)};\n<person> = {alternatives(people)};\n<room> = {alternatives(rooms)};\n")


class Recognizer:
    """pocketsphinx with a grammar of the domain's words; `recognize(audio)` -> n-best hypotheses,
    best first, scores summing to 1."""

    def __init__(self, items: Iterable[str], people: Iterable[str], rooms: Iterable[str], n_best: int = 5):
        from pocketsphinx import Decoder

        self.decoder = Decoder(samprate=SAMPLE_RATE, loglevel="FATAL")
        self.jsgf = grammar(items, people, rooms, known=lambda w: self.decoder.lookup_word(w) is not None)
        try:
            self.decoder.add_jsgf_string("domain", self.jsgf)
            self.decoder.activate_search("domain")
        except (RuntimeError, ValueError) as error:
            raise SpeechError(f"pocketsphinx does not take the grammar: {error}") from None
        self.n_best = n_best

    def recognize(self, audio: bytes) -> list[Hypothesis]:
        d = self.decoder
        d.start_utt()
        d.process_raw(audio, full_utt=True)
        d.end_utt()
        if d.hyp() is None:
            return []
        scores: dict[str, float] = {}
        for n, hypothesis in enumerate(d.nbest()):
            if n >= 10 * self.n_best:
                break
            if hypothesis is None or hypothesis.hypstr is None:
                continue
            text = hypothesis.hypstr.strip()
            if text:
                scores[text] = max(scores.get(text, -math.inf), hypothesis.score)
        best = (d.hyp().hypstr or "").strip()
        if not best:  # silence won: take the best words heard, if any
            if not scores:
                return []
            best = max(scores, key=scores.get)
        scores.setdefault(best, max(scores.values(), default=0.0))
        top = max(scores.values())
        weights = {t: math.exp(s - top) for t, s in scores.items()}
        total = sum(weights.values())
        ranked = sorted(weights.items(), key=lambda kv: (kv[0] != best, -kv[1]))[: self.n_best]
        return [Hypothesis(t, w / total) for t, w in ranked]
