"""A Voice that really speaks and listens: what the robot says is synthesized, and what a person
answers is synthesized as audio, then recognized with pocketsphinx (bwi run --speech).

It wraps another Voice (in simulation, the simulated people's text answers): the person's words
go through the whole audio loop, so the robot hears what the recognizer makes of them, with
n-best hypotheses and their scores, as it would on a real robot.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from dialog.speech import Recognizer, SpeechError, synthesize
from hal.interfaces import Hypothesis, Question, Voice
from hal.request import DONE, Request

Schedule = Callable[[float, Callable[[], None]], None]


class SpeechVoice:
    def __init__(self, inner: Voice, recognizer: Recognizer, schedule: Schedule,
                 emit: Callable[[dict[str, Any]], None]):
        self.inner, self.recognizer, self.schedule, self.emit = inner, recognizer, schedule, emit

    def say(self, text: str) -> None:
        audio = synthesize(text)
        self.emit({"kind": "speech", "said": text, "seconds": round(len(audio) / 32000, 2)})
        self.inner.say(text)

    def listen(self, timeout: float) -> Request[list[Hypothesis]]:
        return self.inner.listen(timeout)

    def ask(self, question: Question, timeout: float) -> Request[list[Hypothesis]]:
        synthesize(question.text)  # the robot speaks (the audio goes to the speaker on a real robot)
        spoken = self.inner.ask(question, timeout)
        heard: Request[list[Hypothesis]] = Request(spoken.what)

        def relay() -> None:
            if spoken.pending:
                self.schedule(0.05, relay)
                return
            if spoken.status != DONE or not spoken.result:
                heard.fail(spoken.reason or "nothing heard")
                return
            said = spoken.result[0].text
            try:
                hypotheses = self.recognizer.recognize(synthesize(said))
            except SpeechError as error:
                heard.fail(str(error))
                return
            recognized = [[h.text, round(h.score, 3)] for h in hypotheses]
            self.emit({"kind": "speech", "heard": said, "recognized": recognized})
            heard.feedback.update(spoken.feedback)
            if hypotheses:
                heard.finish(hypotheses)
            else:
                heard.fail("nothing recognized")

        self.schedule(0.0, relay)
        return heard


def speech_voice_for(inner: Voice, building: Any, items: list[str], schedule: Schedule,
                     emit: Callable[[dict[str, Any]], None]) -> SpeechVoice:
    """A SpeechVoice whose grammar knows the building's people and places and these items."""
    if hasattr(inner, "recognizing"):
        inner.recognizing = False  # the person's own words go to the audio loop, not a simulated misreading
    return SpeechVoice(inner, Recognizer(items, list(building.people), list(building.locations)), schedule, emit)
