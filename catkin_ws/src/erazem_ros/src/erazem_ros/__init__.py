"""Generic ROS helpers shared by the nodes (parameters, actionlib, respawns, detection messages).

Nothing here knows the task; a node's own logic lives in its package's library.
"""
