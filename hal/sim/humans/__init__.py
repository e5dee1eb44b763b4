"""Simulated people with bodies: motion-capture clips and keyframed gestures, and an articulated
humanoid posed by them (issue 19's people who do things)."""
