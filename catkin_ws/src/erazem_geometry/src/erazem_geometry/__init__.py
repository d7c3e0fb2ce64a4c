"""Pure library: pinhole camera model, rigid transforms and occupancy-map
geometry (world-to-map, clearance, nearest wall, wall normals, approach
points), shared by the simulator and the robot's nodes. No rospy here."""
