<?xml version="1.0"?>
<!-- Perception: the three detectors and their three robustifiers.
     roslaunch launch/perception.launch world:=NAME
     Needs sim.launch (or a robot) and navigation.launch running: camera topics, /map, tf map -> camera.
     Raw detections: /face_detections_raw, /ring_detections_raw, /cylinder_detections_raw;
     true positives: /face_detections, /ring_detections, /cylinder_detections;
     markers: /markers/faces, /markers/rings, /markers/cylinders. -->
<launch>
  <!-- One numeric thread per node (env.sh sets the same; see README "threads"). -->
  <env name="OPENBLAS_NUM_THREADS" value="$(optenv OPENBLAS_NUM_THREADS 1)"/>
  <env name="OMP_NUM_THREADS" value="$(optenv OMP_NUM_THREADS 1)"/>
  <!-- World: a name under worlds/ or a path; the face detector trains on its face gallery. -->
  <arg name="world" default="default"/>

  <include file="$(find face_detector)/launch/face_detector.launch">
    <arg name="world" value="$(arg world)"/>
  </include>
  <include file="$(find ring_detector)/launch/ring_detector.launch"/>
  <include file="$(find cylinder_detector)/launch/cylinder_detector.launch"/>

  <include file="$(find robustifier)/launch/robustifiers.launch"/>
</launch>
