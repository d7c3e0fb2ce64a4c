<?xml version="1.0"?>
<!-- The movement controller: /movement (actionlib, erazem_msgs/MovementTask), /movement/queue,
     /markers/exploration. roslaunch launch/movement.launch
     Needs sim.launch (or a robot) and navigation.launch running: /map, tf map -> base_footprint,
     /odom, /move_base, /joint_states; perception.launch for the known wells (/cylinder_detections).
     Every parameter is documented in catkin_ws/src/movement/config/*.yaml. -->
<launch>
  <node pkg="movement" type="movement_controller.py" name="movement" output="screen" respawn="true" respawn_delay="2">
    <rosparam command="load" file="$(find movement)/config/movement.yaml"/>
    <rosparam command="load" file="$(find movement)/config/arm.yaml" ns="arm"/>
    <rosparam command="load" file="$(find movement)/config/exploration.yaml" ns="exploration"/>
  </node>
</launch>
