"""Simulated people with bodies: motion-capture clips and keyframed gestures (clips.py), an
articulated humanoid posed by them (body.py), what a Kinect v2 reports of it (kinect.py), the ten
activities as scripts relative to the robot (scenes.py), and who plays which scene when (director.py).
The robot's body tracker over all of this is hal/sim/skeletons.py."""
