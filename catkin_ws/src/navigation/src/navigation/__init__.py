"""map_server, an amcl-like localiser and a move_base-like planner."""
