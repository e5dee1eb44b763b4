# Things the simulated arm can explore, made like the I Spy objects (their sizes and weights are
# in ../shared/data/ispy/subjects_testing/measurements.csv). Each: a shape (cylinder: radius and
# height; box: width, depth, height; sphere: radius) in metres, the container's own mass and what
# it holds when full (kg), the friction of its surface, bounciness, its colour (RGB 0..1), and `ispy`:
# the I Spy object it is made like (data/etc/object_list.csv), whose words simulated players use for it.
# A building's object is one of these by its name: `o1_mug` is a mug (make_for in things.py).
water_bottle_full:  {shape: cylinder, size: [0.033, 0.22], mass: 0.03, contents: 0.64, friction: 0.7, restitution: 0.05, color: [0.92, 0.92, 0.96], ispy: 22}
water_bottle_empty: {shape: cylinder, size: [0.033, 0.22], mass: 0.03, contents: 0.0, friction: 0.7, restitution: 0.4, color: [0.92, 0.92, 0.96], ispy: 18}
red_water_bottle:   {shape: cylinder, size: [0.036, 0.24], mass: 0.1, contents: 0.5, friction: 0.8, restitution: 0.1, color: [0.85, 0.1, 0.1], ispy: 31}
soda_can_full:      {shape: cylinder, size: [0.033, 0.122], mass: 0.015, contents: 0.355, friction: 0.5, restitution: 0.1, color: [0.8, 0.05, 0.05], ispy: 27}
soda_can_empty:     {shape: cylinder, size: [0.033, 0.122], mass: 0.015, contents: 0.0, friction: 0.5, restitution: 0.5, color: [0.8, 0.05, 0.05], ispy: 27}
tomato_can_full:    {shape: cylinder, size: [0.038, 0.11], mass: 0.06, contents: 0.41, friction: 0.5, restitution: 0.1, color: [0.75, 0.75, 0.78], ispy: 1}
coffee_container:   {shape: cylinder, size: [0.058, 0.14], mass: 0.09, contents: 0.16, friction: 0.8, restitution: 0.2, color: [0.9, 0.75, 0.1], ispy: 3}
pill_jar:           {shape: cylinder, size: [0.025, 0.08], mass: 0.02, contents: 0.012, friction: 0.8, restitution: 0.3, color: [0.1, 0.6, 0.2], ispy: 15}
paper_roll_tube:    {shape: cylinder, size: [0.022, 0.28], mass: 0.017, contents: 0.0, friction: 0.9, restitution: 0.2, color: [0.6, 0.45, 0.3], ispy: 4}
styrofoam_block:    {shape: box, size: [0.07, 0.07, 0.07], mass: 0.014, contents: 0.0, friction: 0.9, restitution: 0.3, color: [0.97, 0.97, 0.97], ispy: 29}
plastic_ball:       {shape: sphere, size: [0.035], mass: 0.026, contents: 0.0, friction: 0.6, restitution: 0.6, color: [1.0, 0.5, 0.0], ispy: 28}
beans_jar:          {shape: cylinder, size: [0.045, 0.12], mass: 0.06, contents: 0.24, friction: 0.8, restitution: 0.1, color: [0.6, 0.3, 0.15], ispy: 23}
mug:                {shape: cylinder, size: [0.035, 0.095], mass: 0.3, contents: 0.0, friction: 0.7, restitution: 0.1, color: [0.2, 0.3, 0.8]}
crate:              {shape: box, size: [0.3, 0.2, 0.15], mass: 2.0, contents: 0.0, friction: 0.8, restitution: 0.05, color: [0.4, 0.3, 0.2]}
