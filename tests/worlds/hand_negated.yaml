# A hand-made map_server map for tests/integration/test_map_server.py: 37 x 53 cells of values
# on both sides of each threshold (numpy default_rng(5)), negated, with a comment in the PGM header.
image: hand_negated.pgm
resolution: 0.1
origin: [1.5, -2.0, 0.0]
negate: 1
occupied_thresh: 0.65
free_thresh: 0.196
