"""The simulator: builds an Erazem world in PyBullet with a TurtleBot-like robot, Kinect, arm and people, in sim time."""
