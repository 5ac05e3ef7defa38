<?xml version="1.0" encoding="UTF-8"?>
<!-- UDPv4 on one interface only, with multicast discovery on it: replace 127.0.0.1 by the
     address of the interface the agents talk on (keep 127.0.0.1 too when processes share a
     machine: Fast DDS reaches a peer on its own host through loopback).
     FASTRTPS_DEFAULT_PROFILES_FILE=deploy/profiles/fixed-interface.xml ftc run ...
     tests/integration/test_profiles.py checks that nothing leaves on another interface. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>ftc_udp_one_interface</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="ftc_fixed_interface" is_default_profile="true">
      <rtps>
        <userTransports><transport_id>ftc_udp_one_interface</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
