<?xml version="1.0"?>
<!-- The whole Erazem system on one world (`make run` wraps this and writes a run folder).
     roslaunch launch/final_task.launch world:=NAME initial_x:=X initial_y:=Y initial_yaw:=YAW
     The initial pose is the localiser's start estimate (the world's robot pose), as an operator
     gives amcl one; tools/run_final_task.py reads it from the world file. -->
<launch>
  <!-- One numeric thread per node (env.sh sets the same; see README "threads"). -->
  <env name="OPENBLAS_NUM_THREADS" value="$(optenv OPENBLAS_NUM_THREADS 1)"/>
  <env name="OMP_NUM_THREADS" value="$(optenv OMP_NUM_THREADS 1)"/>
  <!-- World: a name under worlds/ or a path to a world YAML file. -->
  <arg name="world" default="default"/>
  <arg name="initial_x" default="0.0"/>
  <arg name="initial_y" default="0.0"/>
  <arg name="initial_yaw" default="0.0"/>
  <!-- PyBullet window (needs a display). -->
  <arg name="gui" default="false"/>
  <!-- 1 = real time, as a person watches it; 0 = as fast as the CPU allows. -->
  <arg name="real_time_factor" default="1.0"/>
  <!-- Chance that a person's answer is unintelligible (exercises asking again). -->
  <arg name="mumble_probability" default="0.0"/>
  <!-- Faults (launch/sim.launch): heavier depth noise, lost Kinect frames, rgb/depth stamp offset (s),
       odometry drift; the defaults change nothing. -->
  <arg name="depth_noise_scale" default="1.0"/>
  <arg name="frame_drop_probability" default="0.0"/>
  <arg name="depth_stamp_offset" default="0.0"/>
  <arg name="odometry_drift_scale" default="1.0"/>
  <!-- Fault: the maps given to the robot shifted (m) and turned (deg) against the world. -->
  <arg name="map_shift_x" default="0.0"/>
  <arg name="map_shift_y" default="0.0"/>
  <arg name="map_turn_deg" default="0.0"/>
  <!-- Kinect resolution (the detectors are measured at 640 x 480). -->
  <arg name="camera_width" default="640"/>
  <arg name="camera_height" default="480"/>
  <!-- Run folder pieces: the brain's state/memory JSON and the greeter's WAV files ("" = none / $ROS_HOME). -->
  <arg name="memory_file" default=""/>
  <!-- Benchmarks: a progress JSON the brain starts from (state, woman, memory; "" = the start). -->
  <arg name="start_from" default=""/>
  <arg name="speech_dir" default=""/>
  <!-- Sim seconds before the brain gives the mission up (FAILED, naming the state). -->
  <arg name="time_limit_s" default="900.0"/>
  <!-- Simulator seed (noise, people's wording, mumbles). -->
  <arg name="seed" default="1"/>
  <!-- text: people answer in clean words on /speech/heard; audio: they speak (espeak-ng in room
       noise at speech_snr_db on /speech/audio) and the robot's listener recognises them;
       microphone: the simulated people are silent and a person answers into the sound card
       (erazem_speech's microphone node, docs/speech.md), recognised by the same listener. -->
  <arg name="speech" default="text"/>
  <arg name="speech_snr_db" default="20.0"/>

  <include file="$(dirname)/sim.launch">
    <arg name="world" value="$(arg world)"/>
    <arg name="gui" value="$(arg gui)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="mumble_probability" value="$(arg mumble_probability)"/>
    <arg name="depth_noise_scale" value="$(arg depth_noise_scale)"/>
    <arg name="frame_drop_probability" value="$(arg frame_drop_probability)"/>
    <arg name="depth_stamp_offset" value="$(arg depth_stamp_offset)"/>
    <arg name="odometry_drift_scale" value="$(arg odometry_drift_scale)"/>
    <arg name="map_shift_x" value="$(arg map_shift_x)"/>
    <arg name="map_shift_y" value="$(arg map_shift_y)"/>
    <arg name="map_turn_deg" value="$(arg map_turn_deg)"/>
    <arg name="camera_width" value="$(arg camera_width)"/>
    <arg name="camera_height" value="$(arg camera_height)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="speech" value="$(arg speech)"/>
    <arg name="speech_snr_db" value="$(arg speech_snr_db)"/>
    <arg name="speech_dir" value="$(arg speech_dir)"/>
  </include>
  <include if="$(eval arg('speech') in ('audio', 'microphone'))" file="$(find erazem_speech)/launch/listener.launch"/>
  <include if="$(eval arg('speech') == 'microphone')" file="$(find erazem_speech)/launch/microphone.launch"/>
  <include file="$(dirname)/navigation.launch">
    <arg name="initial_x" value="$(arg initial_x)"/>
    <arg name="initial_y" value="$(arg initial_y)"/>
    <arg name="initial_yaw" value="$(arg initial_yaw)"/>
  </include>
  <include file="$(dirname)/perception.launch">
    <arg name="world" value="$(arg world)"/>
  </include>
  <include file="$(dirname)/movement.launch"/>
  <include file="$(find brain)/launch/greeter.launch">
    <arg name="output_dir" value="$(arg speech_dir)"/>
  </include>
  <include file="$(find brain)/launch/brain.launch">
    <arg name="world" value="$(arg world)"/>
    <arg name="memory_file" value="$(arg memory_file)"/>
    <arg name="start_from" value="$(arg start_from)"/>
    <arg name="time_limit_s" value="$(arg time_limit_s)"/>
    <arg name="speech" value="$(arg speech)"/>
  </include>
</launch>
