<?xml version="1.0"?>
<!-- The whole graph in launch's XML front end, the twin of graph.launch.py (see its docstring):
     ros2 launch sampex_att_ros graph.launch.xml bag:=BAG output:=DIR [rate:=1.0] [namespace:=sat1]
     DIR gets DIR/bag and DIR/counts.yaml.  The remap /clock:=clock is relative, so /clock moves
     into the namespace with the graph.  Unlike the Python file it lists the built-in estimators
     itself and does not end the launch when a node fails (a failed consumer still ends the
     replay: the player reports it and stops). -->
<launch>
  <arg name="bag" description="bag or MDF directory to replay"/>
  <arg name="output" description="output directory: gets DIR/bag and DIR/counts.yaml"/>
  <arg name="rate" default="1.0" description="replay rate (0 = as fast as possible)"/>
  <arg name="namespace" default="" description="namespace of the whole graph (no leading /)"/>
  <let name="cfg" value="$(find-pkg-share sampex_att_ros)/config"/>

  <node pkg="sampex_att_ros" exec="recorder" name="recorder" namespace="$(var namespace)" output="screen">
    <param from="$(var cfg)/recorder.yaml"/>
    <param name="use_sim_time" value="true"/>
    <param name="output" value="$(var output)/bag" type="str"/>
    <param name="counts_file" value="$(var output)/counts.yaml" type="str"/>
    <param name="bag_time" value="header"/>
    <param name="exit_on_finished" value="true"/>
    <remap from="/clock" to="clock"/>
  </node>
  <node pkg="sampex_att_ros" exec="acs_triad" name="acs_triad" namespace="$(var namespace)" output="screen">
    <param from="$(var cfg)/acs_triad.yaml"/>
    <param name="use_sim_time" value="true"/>
    <param name="exit_on_finished" value="true"/>
    <remap from="/clock" to="clock"/>
  </node>
  <node pkg="sampex_att_ros" exec="rtsf" name="rtsf" namespace="$(var namespace)" output="screen">
    <param from="$(var cfg)/rtsf.yaml"/>
    <param name="use_sim_time" value="true"/>
    <param name="exit_on_finished" value="true"/>
    <remap from="/clock" to="clock"/>
  </node>
  <node pkg="sampex_att_ros" exec="ground_correction" name="ground_correction" namespace="$(var namespace)"
        output="screen">
    <param from="$(var cfg)/ground_correction.yaml"/>
    <param name="use_sim_time" value="true"/>
    <param name="exit_on_finished" value="true"/>
    <remap from="/clock" to="clock"/>
  </node>
  <node pkg="sampex_att_ros" exec="player" name="player" namespace="$(var namespace)" output="screen">
    <param from="$(var cfg)/player.yaml"/>
    <param name="bag" value="$(var bag)" type="str"/>
    <param name="rate" value="$(var rate)"/>
    <remap from="/clock" to="clock"/>
  </node>
</launch>
