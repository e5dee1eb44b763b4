"""Hardware abstraction layer: the robot interfaces that skills see, and their backends.

`hal.interfaces` declares the interfaces and their message dataclasses; `hal.sim` is the
simulation backend; a real-robot backend (`hal.ros`) comes later. `hal.backends` picks one by name.
"""
