# brain: the match-maker automaton (nodes/brain.py, brain.automaton).
# `world` (the face gallery: ids, roles, hair) and `memory_file` are set by the launch file.

time_limit_s: 900.0          # sim s: the mission ends in FAILED (naming the state) after this long
perception_topics: [/face_detections_raw, /ring_detections_raw, /cylinder_detections_raw]
perception_timeout_s: 600.0  # wall s to wait for every detector to publish (the face recogniser trains a new world's gallery first)
start_delay_s: 2.0           # sim s to wait before the first task, so trusted objects and tf arrive
server_timeout_s: 60.0       # wall s to wait for the movement controller (/movement) at start-up
nudge_distance_m: 0.25       # a person who did not hear the question: step this much closer, ask again
wander_passes: 2             # full exploration tours before a missing object is reported and the mission fails

# --- dialogue ---
reply_timeout_s: 6.0         # sim s to wait for /speech/heard after each question
manual_timeout_s: 60.0       # sim s to wait for the operator (/speech/manual or the terminal) after two failures
show_image_settle_s: 0.5     # sim s between publishing /brain/shown_image and asking Gargamel

# --- movement tasks: sim s before the brain cancels a task and reports a time-out ---
# (the controller has its own, shorter time-outs; these catch a controller that stopped answering)
task_timeout_s:
  localise: 90.0
  approach: 400.0
  fine_approach: 120.0
  wander: 1200.0
  toss_coin: 60.0
  pick_ring: 60.0
  drop_ring: 60.0
