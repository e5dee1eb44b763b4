"""The view's server under fuzz (tests/security/fuzz_view.py): nothing an attacker sends crashes it or
costs the robot a tick, and everything it drops is logged with the reason."""

from tests.security.fuzz_view import ViewSurface
from tests.security.fuzzing import fuzz

EXAMPLES = 400


def test_nothing_sent_to_the_view_crashes_it_or_costs_a_tick_and_every_drop_says_why():
    with ViewSurface() as surface:
        tally = fuzz(surface, examples=EXAMPLES)
        reasons = surface.log.saying("refused ") + surface.log.saying("dropped ")
    assert tally.tried == EXAMPLES and tally.crashes == 0 and tally.ticks_lost == 0, tally
    assert tally.dropped > EXAMPLES // 2 and tally.dropped == len(reasons)
    assert surface.unlogged == 0 and surface.wrongly_taken == 0
    assert all(reason.split(": ", 1)[1] for reason in reasons)  # each with its reason
    assert surface.robot.taken > 0  # answers to the question being asked were taken all along
