<?xml version="1.0" encoding="UTF-8"?>
<!-- UDPv4 only, on every interface, with Fast DDS's multicast discovery: a LAN of machines.
     No shared memory. FASTRTPS_DEFAULT_PROFILES_FILE=deploy/profiles/udp-only.xml ftc run ...
     The profile chooses the transports, so ftc applies neither --discovery nor --interface
     (docs/dds.md, "XML profiles"). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>ftc_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="ftc_udp_only" is_default_profile="true">
      <rtps>
        <userTransports><transport_id>ftc_udp</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
