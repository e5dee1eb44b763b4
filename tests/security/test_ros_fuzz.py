"""Fuzzing the ROS topics of a robot ticking over a real rosmaster, and a served robot's
move_base_simple/goal and make_plan (tests/security/fuzz_ros.py): no tick raises, no tick is lost,
make_plan always answers, and every message dropped is logged with its topic and a reason."""

from tests.ros_support import ros_or_skip

ros_or_skip()

from tests.security.fuzz_ros import RosSurface  # noqa: E402
from tests.security.fuzzing import fuzz  # noqa: E402

EXAMPLES = 300  # about 5 s of fuzzing on a quiet machine (tally.seconds)


def test_fuzzing_the_ros_topics_crashes_nothing_and_every_drop_says_why():
    with RosSurface() as surface:
        tally = fuzz(surface, examples=EXAMPLES)
    assert tally.tried == EXAMPLES
    assert (tally.crashes, tally.ticks_lost) == (0, 0), surface.problems[:5]
    assert tally.dropped > EXAMPLES // 3  # most of what it sends is hostile
    assert len(surface.logged) == tally.dropped and all(reason for _, reason in surface.logged)
