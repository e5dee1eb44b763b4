"""Fuzzing the fleet against the real Mosquitto, coordinator and robot (tests/security/fuzz_fleet.py):
whatever someone holding the submit password or a robot's sends, nothing crashes, the robot loses no
tick, and every message dropped was dropped with a reason said."""

import pytest

from tests.security.fuzz_fleet import FleetSurface
from tests.security.fuzzing import fuzz

pytestmark = pytest.mark.needs("mosquitto")
EXAMPLES = 150  # some 8 s here; bench/fuzz.py runs the same surface for longer


def test_the_fleet_survives_what_an_attacker_with_the_submit_or_a_robot_s_password_sends():
    with FleetSurface() as surface:
        tally = fuzz(surface, examples=EXAMPLES)
        assert tally.tried == EXAMPLES
        assert (tally.crashes, tally.ticks_lost) == (0, 0), (tally, surface.errors)
        assert tally.dropped > 0 and surface.unexplained == 0, (tally, surface.unexplained)
