<?xml version="1.0"?>
<!-- The whole graph in launch's XML front end: the twin of graph.launch.py, which it includes,
     so both start the same nodes (read from the estimator registry when the launch runs) with
     the same launch arguments, declared once there (see its docstring):
     ros2 launch sampex_att_ros graph.launch.xml bag:=BAG output:=DIR [rate:=R] [namespace:=sat1] -->
<launch>
  <include file="$(find-pkg-share sampex_att_ros)/launch/graph.launch.py"/>
</launch>
