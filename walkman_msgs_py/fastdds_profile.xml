<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS settings of the walkman graph (walkman_msgs_py/dds.py; the orchestrator points
  FASTRTPS_DEFAULT_PROFILES_FILE here for every node it starts, unless the user set one).
  Only timing of the protocol; QoS (reliability, history, depth, durability) stay the topic table's.
  - participant announcements every 0.25 s (default 3 s) and 20 initial ones 50 ms apart
    (default 5 x 100 ms): a node started after the others matches its readers within one
    announcement period instead of up to the default's;
  - writer heartbeats every 0.1 s (default 3 s): a reliable writer waiting for its readers'
    acknowledgements at exit (the sim bridge, so the recorder has everything) waits at most one
    heartbeat period.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="walkman_participant" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <initialAnnouncements>
              <count>20</count>
              <period><sec>0</sec><nanosec>50000000</nanosec></period>
            </initialAnnouncements>
            <leaseAnnouncement><sec>0</sec><nanosec>250000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
    <data_writer profile_name="walkman_writer" is_default_profile="true">
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
  </profiles>
</dds>
