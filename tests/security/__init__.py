"""Attacks on every network surface (the fleet's broker, the view's web server, the ROS topics), each
against the real server, and the fuzzing of what those surfaces accept (tests/security/fuzzing.py)."""
