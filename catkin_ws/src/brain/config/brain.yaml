# brain: the match-maker automaton (nodes/brain_node.py, brain.automaton, brain.body).
# `world` (the face gallery: ids, roles, hair) and `memory_file` are set by the launch file.

time_limit_s: 900.0          # sim s: the mission ends in FAILED (naming the state) after this long
perception_topics: [/face_detections_raw, /ring_detections_raw, /cylinder_detections_raw]
perception_timeout_s: 600.0  # wall s to wait for every detector to publish (the face recogniser trains a new world's gallery first)
start_delay_s: 2.0           # sim s to wait before the first task, so trusted objects and tf arrive
server_timeout_s: 60.0       # wall s to wait for the movement controller (/movement) at start-up
nudge_distance_m: 0.25       # a person who did not hear the question: step this much closer, ask again
max_unanswered: 2            # conversations a woman may leave unanswered (three asks each) before she is given up; and faces
                             # trusted as Gargamel asked in vain before the mission fails (a face nobody answers for is misnamed)
wander_passes: 2             # full exploration tours before a missing object is reported and the mission fails

# --- is a trusted well or ring still there? (brain.sightings) ---
# Before tossing the coin (picking the ring) the brain looks for raw detections of the well
# (ring), made since it set off towards it, near where it was trusted; without one it looks
# again from the object's viewing point, then from the nearest place the camera saw it from
# (raw detections keep the base's pose), and without one then the object has moved: it is
# forgotten (here and by its robustifier, ~forget) and searched for again.
confirm_topics: [/cylinder_detections_raw, /ring_detections_raw]
confirm_distance_m: 0.3      # m from the trusted position a raw detection must be to confirm it
confirm_timeout_s: 4.0       # sim s to keep looking, standing at the approach point, before it counts as gone
max_moved: 2                 # times a well or ring may be found gone (or trusted where no arm point fits); then it is trusted without looking, or the mission fails (a blind detector must not loop)
max_missed: 2                # times the arm task may fail at a well or ring (the hook read empty after a pick: the estimate was off); each time it is measured again from its viewing point, then the mission fails
remeasure_watch_s: 8.0       # sim s to watch, from its viewing point, a well or ring forgotten because no safe arm point fits its estimate
view_min_distance_m: 0.9     # m, a viewing point stands at least this far from the object: nearer, a well's surface is inside the Kinect's 0.45 m blind range (bench_detectability: no well detected at 0.6 m, all at 0.9 m)
seen_from_extra_m: 0.15      # m: a place the camera saw an object from is looked from again only this much farther than its
                             # viewing distance (1.41 m for a ring 0.8 m up): the robot stops up to 8 cm short of a goal, and
                             # gen_1076's look from 1.41 m saw nothing of a ring there (detectability: none at 1.2 m, all at 1.6)
# The last centimetres by sight: standing at a well's or ring's approach point, the brain waits
# for fresh sightings of it and moves the toss or pick-up stand to where they place it (their
# median), in the map frame the fine approach then drives in, so the localiser's error there
# cancels; with fewer sightings the trusted estimate stands.
measure_by_sight: true
measure_sightings: 3         # sightings from the approach point that make a fresh measurement
measure_timeout_s: 4.0       # sim s to wait for them, standing still (the ring detector sees one frame a second standing)
measure_min_sightings: 2     # at the time-out this many do, when they agree within measure_agreement_m (a well seen
measure_agreement_m: 0.05    # twice, standing, was 5.5 cm from a trusted estimate made in turns, which a coin misses by)
measure_max_turn_rate: 0.3   # rad/s: sightings from frames taken while the base turned faster do not count (a depth
                             # image stamped 100 ms late placed a ring 10 cm along its wall at 0.6 rad/s, gen_1074)
measure_lookback_s: 4.0      # sim s before arriving whose sightings count too (a ring 0.8 m up leaves the view in the last half metre)
# Seen too few times from its approach point (a ring 0.8 m up is out of the Kinect's view nearer
# than 1.4 m; an approach that turns at its end never saw it in its last seconds), an object of
# these kinds is measured at its viewing point, and the robot comes back to the approach point.
# The detour costs 20-40 sim s; a fresh ring place was 1.6 cm off where the arm meets it against
# 2.3 cm for the trusted one, wells 1.1 cm either way (bench_by_sight), and every well was seen
# enough at its approach point then; with depth stamped 100 ms late a well trusted from frames of
# turns 7.6 cm off was seen once there, and the coin missed (gen_1072). [] for none.
measure_from_view: [ring, cylinder]
# After the arm task the robot backs straight out to where its approach ended (the planner
# stops short of an approach point too close to walls, in a corner), when that is this near
# the approach point; else to the approach point itself.
step_back_max_off_m: 0.6     # m: the planner's goal_snap_radius (0.5) and its goal tolerance

# --- objects of unknown colour ---
# The ring detector leaves a ring's colour unknown when the camera moved too much for its
# RGB and depth to be in step; before an exploration tour for a ring or well, the brain
# goes to each trusted one of unknown colour and watches it standing still.
watch_timeout_s: 3.0         # sim s to watch from its approach point for its colour to be known

# --- faces glimpsed but never trusted ---
# A face the camera passed while turning or driving may give fewer detections than the face
# robustifier needs to trust it. Before each exploration tour for Gargamel or a woman, the
# brain goes to each such candidate that may be the one searched for (its label is unknown,
# or is a wanted person not trusted elsewhere) and watches it standing still.
glimpse_topics: [/face_candidates]   # candidates from the robustifiers (~candidate_topic)
glimpse_max_age_s: 6.0       # sim s: a candidate not re-sent for this long was trusted or dropped (3 x republish_period)
glimpse_watch_s: 6.0         # sim s to watch a glimpsed face from its approach point

# --- dialogue ---
reply_timeout_s: 6.0         # sim s to wait for /speech/heard after each question
manual_timeout_s: 60.0       # sim s to wait for the operator (/speech/manual or the terminal) after two failures
# colours the recogniser hears in place of another even when sure ("I love black" as "i love blue"):
# one sure reply of these is checked by asking again, taken when a second sure one agrees
# (docs/speech.md). brain.launch empties it for speech:=text, whose words are never misheard.
double_checked_colours: [blue]
# colours it never heard in place of another when unsure, at 20 dB (the wrong unsure ones were
# blue, green, yellow; at 10 dB red too: docs/speech.md): an unsure reply of these is repeated
# ("I understood red. To be sure, ...?") and taken when the next reply agrees; any other unsure
# colour is asked again in other words
confirmed_when_unsure: [black, red, white]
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

# --- where the arm works from (movement.arm_points, bench/bench_arm_points.py) ---
# The toss and pick stands: every direction around a well, within ring_max_off_axis_deg of a
# ring's hole axis, searched for a spot the body fits with margin_m to spare, and the cheapest
# by drive from the approach point, distance off the arm's best reach and missing clearance.
arm_points:
  robot_radius_m: 0.18         # the base's radius (movement.yaml robot_radius_m)
  well_radius_m: 0.12          # a wishing well's radius
  margin_m: 0.03               # least room between the body and a wall, block or well
  search_step_m: 0.005         # m between stands tried along each direction
  coin_min_reach_m: 0.30       # nearest well centre ahead a toss pose reaches (arm.yaml toss_reach_m)
  coin_max_reach_m: 0.45       # farthest (the far toss pose 0.40 + 0.05)
  ring_min_reach_m: 0.30       # nearest ring to the right a reach pose reaches (arm.yaml ring_reach_m)
  ring_max_reach_m: 0.43       # farthest ring to the right the reach poses get within 3 cm of
  coin_best_reach_m: 0.35      # the middle toss pose (toss_coin)
  ring_best_reach_m: 0.35      # the middle reach pose (reach_ring_right)
  direction_step_deg: 10.0     # directions tried around the object
  ring_max_off_axis_deg: 45.0  # a ring is reached within this of its hole axis
  coin_max_off_axis_deg: 180.0 # a well from any direction (the coin drops from above)
  drive_cost_per_m: 1.0        # cost of each metre from the approach point to the stand
  reach_cost_per_m: 2.0        # ... of each metre off the arm's best reach
  clearance_cost_per_m: 4.0    # ... of each metre of clearance short of the comfortable one
  comfortable_clearance_m: 0.08  # clearance beyond margin_m that costs nothing
  retry_min_turn_deg: 20.0     # after a miss, the next stand turns at least this around the object
  retry_min_step_m: 0.03       # ... or stands at least this nearer or farther (another arm pose)
  # An approach point outside the region the robot can drive to (static map and known wells) moves
  # round the object to the reachable direction nearest the detector's (a ring: only the far end of
  # its hole axis). gen_1077: a well 0.4 m beyond a door, seen from the room, shut that door for the
  # robot in the corridor, and the approach into the room failed three times.
  reach_wall_room_m: 0.23      # room from walls (planner.yaml robot_radius + footprint_padding)
  reach_well_room_m: 0.55      # room from a well's centre: more than the planner's 0.45 (radius,
                               # inscribed, live_padding, a cell), as its live marks spread wider
                               # (gen_1077's door shut with 0.605 m from the well's centre to the jamb)
  reach_extra_distances_m: [0.0, 0.1, 0.2]  # farther than the approach point's distance, tried in turn
