<?xml version="1.0"?>
<!-- Navigation: the amcl-like localiser and the move_base-like planner.
     roslaunch launch/navigation.launch initial_x:=X initial_y:=Y initial_yaw:=YAW
     Needs sim.launch (or a robot) running: /map, /scan, tf odom -> base_footprint. -->
<launch>
  <!-- One numeric thread per node (env.sh sets the same; see README "threads"). -->
  <env name="OPENBLAS_NUM_THREADS" value="$(optenv OPENBLAS_NUM_THREADS 1)"/>
  <env name="OMP_NUM_THREADS" value="$(optenv OMP_NUM_THREADS 1)"/>
  <!-- The localiser's initial estimate in map (the world's robot start pose). -->
  <arg name="initial_x" default="0.0"/>
  <arg name="initial_y" default="0.0"/>
  <arg name="initial_yaw" default="0.0"/>
  <!-- Seed of the particle filter; -1 = from the OS. -->
  <arg name="seed" default="-1"/>
  <!-- The map the localiser matches scans against: sim.launch serves the walls at 2.5 cm on
       /localisation_map; with a robot that has only /map, pass localisation_map:=/map. -->
  <arg name="localisation_map" default="/localisation_map"/>

  <node pkg="navigation" type="localiser.py" name="localiser" output="screen" respawn="true" respawn_delay="2">
    <rosparam command="load" file="$(find navigation)/config/localiser.yaml"/>
    <param name="initial_pose_x" value="$(arg initial_x)" type="double"/>
    <param name="initial_pose_y" value="$(arg initial_y)" type="double"/>
    <param name="initial_pose_a" value="$(arg initial_yaw)" type="double"/>
    <param name="seed" value="$(arg seed)" type="int"/>
    <remap from="map" to="$(arg localisation_map)"/>
  </node>

  <node pkg="navigation" type="planner.py" name="planner" output="screen" respawn="true" respawn_delay="2">
    <rosparam command="load" file="$(find navigation)/config/planner.yaml"/>
  </node>
</launch>
