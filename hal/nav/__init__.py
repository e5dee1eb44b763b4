"""The navigation stack for robots that have none of their own (the simulation's, a bare base's):
costmap, global planner, local controller, localization, and the floor multiplexer behind a
`Navigator`. It sees only the robot's sensors and the building's maps, never ground truth.
"""

from world.storage import use_numba_cache

use_numba_cache()  # before any of the stack's kernels imports numba (world/storage.py says why)
