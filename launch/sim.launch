<?xml version="1.0"?>
<!-- The simulator: PyBullet world, TurtleBot-like robot with Kinect and arm, people, events.
     roslaunch launch/sim.launch world:=NAME
     Sim time: the bridge publishes /clock; every node here uses /use_sim_time. -->
<launch>
  <!-- One numeric thread per node (env.sh sets the same; see README "threads"). -->
  <env name="OPENBLAS_NUM_THREADS" value="$(optenv OPENBLAS_NUM_THREADS 1)"/>
  <env name="OMP_NUM_THREADS" value="$(optenv OMP_NUM_THREADS 1)"/>
  <!-- World: a name under worlds/ or a path to a world YAML file. -->
  <arg name="world" default="default"/>
  <!-- Depth noise, odometry drift and the rgb/depth stamp offset; false for exactness tests. -->
  <arg name="noise" default="true"/>
  <!-- Sim seconds per wall second: 0 = as fast as the CPU allows (tests), 1 = real time (interactive). -->
  <arg name="real_time_factor" default="0"/>
  <!-- Kinect image size and frame rate. -->
  <arg name="camera_width" default="640"/>
  <arg name="camera_height" default="480"/>
  <arg name="camera_rate" default="10.0"/>
  <!-- Kinect render worker processes, each a band of rows, overlapping the physics (bridge.yaml
       camera_latency_s); 0 = render in the simulator's own process. -->
  <arg name="render_processes" default="2"/>
  <!-- PyBullet's own window (needs a display). -->
  <arg name="gui" default="false"/>
  <!-- Tests only: place the robot elsewhere than the world's start, "x y yaw" in map. -->
  <arg name="start_pose" default=""/>
  <!-- Chance that a person's answer is unintelligible. -->
  <arg name="mumble_probability" default="0.0"/>
  <!-- Seconds added to the depth images' stamps (unsynchronised rgb/depth; only with noise on). -->
  <arg name="depth_stamp_offset" default="0.0"/>
  <!-- Faults (pybullet_bridge/faults.py): depth sigma x this, the share of Kinect frames lost (images,
       scan and cloud alike), wheel scale errors and slip x this. The defaults change nothing. -->
  <arg name="depth_noise_scale" default="1.0"/>
  <arg name="frame_drop_probability" default="0.0"/>
  <arg name="odometry_drift_scale" default="1.0"/>
  <!-- Seed of the depth noise, drift and people's wording. -->
  <arg name="seed" default="1"/>
  <!-- How people answer: text (clean words on /speech/heard, fast) or audio (espeak-ng voices in
       room noise on /speech/audio, pybullet_bridge's people_voice; the robot needs its listener). -->
  <arg name="speech" default="text"/>
  <!-- audio: signal-to-noise ratio of the answers in the room noise, dB. -->
  <arg name="speech_snr_db" default="20.0"/>
  <!-- audio: folder for the people's utterances (WAV, in <speech_dir>/people); "" = $ROS_HOME/people_voice. -->
  <arg name="speech_dir" default=""/>
  <!-- Fault: the maps the robot is given are displaced against the world, shifted by
       (map_shift_x, map_shift_y) m and turned map_turn_deg about their centre. -->
  <arg name="map_shift_x" default="0.0"/>
  <arg name="map_shift_y" default="0.0"/>
  <arg name="map_turn_deg" default="0.0"/>
  <!-- Cell size (m) of the localiser's map, /localisation_map (/map stays 0.05 m). -->
  <arg name="localisation_map_resolution" default="0.025"/>

  <param name="/use_sim_time" value="true"/>

  <node pkg="pybullet_bridge" type="bridge.py" name="pybullet_bridge" output="screen" required="true">
    <rosparam command="load" file="$(find pybullet_bridge)/config/bridge.yaml"/>
    <param name="world" value="$(arg world)"/>
    <param name="noise" value="$(arg noise)"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="camera_width" value="$(arg camera_width)"/>
    <param name="camera_height" value="$(arg camera_height)"/>
    <param name="camera_rate" value="$(arg camera_rate)"/>
    <param name="render_processes" value="$(arg render_processes)"/>
    <param name="gui" value="$(arg gui)"/>
    <param name="start_pose" value="$(arg start_pose)" type="str"/>
    <param name="mumble_probability" value="$(arg mumble_probability)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="depth_stamp_offset" value="$(arg depth_stamp_offset)" type="double"/>
    <param name="depth_noise_scale" value="$(arg depth_noise_scale)" type="double"/>
    <param name="frame_drop_probability" value="$(arg frame_drop_probability)" type="double"/>
    <param name="odometry_drift_scale" value="$(arg odometry_drift_scale)" type="double"/>
    <param name="speech" value="$(arg speech)"/>
  </node>

  <!-- speech:=audio: the people's answers as sound (simulator side). -->
  <node if="$(eval arg('speech') == 'audio')" pkg="pybullet_bridge" type="people_voice.py"
        name="people_voice" output="screen" required="true">
    <rosparam command="load" file="$(find pybullet_bridge)/config/people_voice.yaml"/>
    <param name="world" value="$(arg world)"/>
    <param name="snr_db" value="$(arg speech_snr_db)" type="double"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="output_dir" value="$(eval arg('speech_dir') + '/people' if arg('speech_dir') else '')"/>
  </node>

  <!-- The static map of the same world (generated from its walls when missing or stale). -->
  <node pkg="navigation" type="map_server.py" name="map_server" output="screen">
    <rosparam command="load" file="$(find navigation)/config/map_server.yaml"/>
    <param name="world" value="$(arg world)"/>
    <param name="shift_x" value="$(arg map_shift_x)" type="double"/>
    <param name="shift_y" value="$(arg map_shift_y)" type="double"/>
    <param name="turn_deg" value="$(arg map_turn_deg)" type="double"/>
  </node>
  <!-- The localiser's map of the same walls at 2.5 cm: on a 5 cm map thin walls' faces lie up
       to 2.5 cm off, and the localiser's error with them (docs/navigation.md). -->
  <node pkg="navigation" type="map_server.py" name="localisation_map_server" output="screen">
    <rosparam command="load" file="$(find navigation)/config/map_server.yaml"/>
    <param name="world" value="$(arg world)"/>
    <param name="shift_x" value="$(arg map_shift_x)" type="double"/>
    <param name="shift_y" value="$(arg map_shift_y)" type="double"/>
    <param name="turn_deg" value="$(arg map_turn_deg)" type="double"/>
    <param name="resolution" value="$(arg localisation_map_resolution)" type="double"/>
    <remap from="map" to="localisation_map"/>
    <remap from="map_metadata" to="localisation_map_metadata"/>
  </node>
</launch>
