# map_server parameters (nodes/map_server.py). The map itself comes from the
# launch file: ~map_file (a map_server YAML) or ~world (a world name or path,
# whose map is generated from its walls when missing or older than the world).

# Frame the published /map is in (REP-105: the fixed world frame).
frame_id: map
