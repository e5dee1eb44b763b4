"""`bwi sim serve`: the pybullet simulation (hal/sim) served as ROS robots, over the topics and actions the
ROS backend (hal/ros) speaks: `server` (odometry, scans, tf, move_base, the clock), `dialog` (the robot side
of asking people, answered by the simulated people), `arm` (the simulated arm at its table) and `maps`
(each robot's multimap server, with BWI's semantic layers from `layers`; `bwi map serve` runs it alone).

It joins the two backends, so it is neither: hal.sim and hal.ros never import each other, and only this
package imports both.
"""

import hal.ros  # noqa: F401  (before rospy: it puts Debian's dist-packages, where ROS 1 lives, on the path)
