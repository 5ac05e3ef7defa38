<?xml version="1.0" encoding="UTF-8"?>
<!-- For the ROS 2 side (rmw_fastrtps_cpp), not for ftc: lets `ros2 topic echo`, rosbag2 or
     foxglove_bridge on this machine discover a run of `ftc run --naming ros2` in ftc's default
     loopback discovery (unicast to 127.0.0.1, no multicast), as tests/tools/ftc_ros2_probe.cc does.
       export RMW_IMPLEMENTATION=rmw_fastrtps_cpp
       export FASTRTPS_DEFAULT_PROFILES_FILE=$PWD/deploy/profiles/ros2-localhost.xml
       export ROS_DOMAIN_ID=<the run's domain>
       ros2 topic echo /ftc/leader ftc_msgs/msg/LeaderState
     docs/ros2.md. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>ros2_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="ros2_localhost" is_default_profile="true">
      <rtps>
        <userTransports><transport_id>ros2_udp_loopback</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
        </builtin>
        <defaultUnicastLocatorList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </defaultUnicastLocatorList>
      </rtps>
    </participant>
  </profiles>
</dds>
