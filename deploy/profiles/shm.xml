<?xml version="1.0" encoding="UTF-8"?>
<!-- Shared memory between the processes of one machine, UDP on loopback for discovery.
     FASTRTPS_DEFAULT_PROFILES_FILE=deploy/profiles/shm.xml ftc run ...
     The profile chooses the transports, so ftc applies neither --discovery nor --interface
     (docs/dds.md, "XML profiles"). Segments live in /dev/shm while the run runs. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>ftc_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>ftc_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="ftc_shm" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>ftc_shm</transport_id>
          <transport_id>ftc_udp_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
