"""Real-robot backend over ROS (later issue). For now it holds the real robot's wall clock."""
