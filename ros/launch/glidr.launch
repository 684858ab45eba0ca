<!-- glidr ros as a node: ROS_PACKAGE_PATH=build/ros roslaunch glidr glidr.launch input:=/velodyne_points
     The parameters are the node's private ones (~model, ~slam_points, ~odometry). -->
<launch>
  <arg name="input" default="/velodyne_points"/>
  <arg name="model" default=""/>
  <arg name="slam_points" default="masked"/>
  <arg name="odometry" default="false"/>
  <node pkg="glidr" type="glidr" name="glidr" args="ros" output="screen" required="true">
    <remap from="input" to="$(arg input)"/>
    <param name="model" value="$(arg model)"/>
    <param name="slam_points" value="$(arg slam_points)"/>
    <param name="odometry" value="$(arg odometry)"/>
  </node>
</launch>
