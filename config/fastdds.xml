<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS profile of HSI Lab (loaded through FASTRTPS_DEFAULT_PROFILES_FILE by scripts/env.sh).
     Reliable writers send heartbeats every 20 ms instead of the default 3 s, so readers
     acknowledge promptly: replay's flow control (wait_for_all_acked) and recovery of a lost
     sample then take milliseconds, not seconds. Discovery stays on localhost (set by
     ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <data_writer profile_name="hsi_default_writer" is_default_profile="true">
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>20000000</nanosec>
        </heartbeatPeriod>
      </times>
    </data_writer>
  </profiles>
</dds>
