<?xml version="1.0"?>
<package format="3">
  <name>hsi_analysis</name>
  <version>0.1.0</version>
  <description>HSI Lab analysis: DLFs, HSI delta metrics, identification, statistics, MSMD calibration, reports and the analysis node.</description>
  <maintainer email="dev@hsilab.example.org">HSI Lab</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>hsi_msgs</exec_depend>
  <exec_depend>hsi_model</exec_depend>
  <exec_depend>hsi_acquisition</exec_depend>
  <export><build_type>ament_python</build_type></export>
</package>
