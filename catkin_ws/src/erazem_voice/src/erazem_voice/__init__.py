"""Speech synthesis and sound that the robot and the simulator both use (neither side's package)."""
