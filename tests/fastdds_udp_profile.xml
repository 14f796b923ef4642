<?xml version="1.0" encoding="UTF-8" ?>
<!--
  The graph's Fast DDS profile (walkman_msgs_py/fastdds_profile.xml) over UDP loopback only, for
  the tests that judge timing after the suite has killed nodes (test_replay.py's loopback_group,
  the driver contract run by test_rigid_body_driver.py): Fast DDS' shared-memory transport
  stalls a writer ~334 ms when a port it writes to holds a listener of a killed or stopped
  process (the suite kills and SIGSTOPs nodes on purpose), which says nothing about the replay.
  Loopback only: the interface white list and unicast discovery through the initial peer
  127.0.0.1 (what ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST does, which also re-enables the
  shared-memory transport, so the processes run without it). The protocol timing is the graph's.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>walkman_udp</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="walkman_participant" is_default_profile="true">
      <rtps>
        <userTransports><transport_id>walkman_udp</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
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
