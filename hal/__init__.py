"""Hardware abstraction layer: the robot interfaces that skills see, and their backends.

`hal.interfaces` declares the interfaces and their message dataclasses; `hal.sim` is the
simulation backend; `hal.ros` the real robot. `hal.backends` picks one by the mission's name.
"""
