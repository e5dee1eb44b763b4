"""Person detection and activity recognition from the robot's sensors."""
