<?xml version="1.0"?>
<!-- The brain alone (with sim, navigation, perception and movement running):
     roslaunch brain brain.launch world:=NAME -->
<launch>
  <!-- World: a name under worlds/ or a path; only its face gallery (ids, roles, hair) is read. -->
  <arg name="world" default="default"/>
  <!-- JSON file the brain keeps its state and memory in ("" = none). -->
  <arg name="memory_file" default=""/>
  <!-- Benchmarks: a progress JSON to start the mission from (its state and memory; "" = the start). -->
  <arg name="start_from" default=""/>
  <!-- Sim seconds before the mission is given up. -->
  <arg name="time_limit_s" default="900.0"/>
  <!-- How people answer (final_task.launch's speech:=): text words are never misheard. -->
  <arg name="speech" default="text"/>
  <node pkg="brain" type="brain_node.py" name="brain" output="screen" respawn="true" respawn_delay="2">
    <rosparam command="load" file="$(find brain)/config/brain.yaml"/>
    <param name="world" value="$(arg world)"/>
    <param name="memory_file" value="$(arg memory_file)"/>
    <param name="start_from" value="$(arg start_from)"/>
    <param name="time_limit_s" value="$(arg time_limit_s)"/>
    <rosparam if="$(eval speech == 'text')" param="double_checked_colours">[]</rosparam>
  </node>
</launch>
