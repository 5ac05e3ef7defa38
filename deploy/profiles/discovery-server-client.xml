<?xml version="1.0" encoding="UTF-8"?>
<!-- Every participant a client of one Fast DDS Discovery Server (server id 0) at 127.0.0.1:11811,
     started with `fast-discovery-server -i 0 -l 127.0.0.1 -p 11811`; replace the address for a
     server on another machine. UDPv4 on loopback only (add your interface's address beside it).
     FASTRTPS_DEFAULT_PROFILES_FILE=deploy/profiles/discovery-server-client.xml ftc run ...
     (ftc's own `--discovery server` does the same without a profile: deploy/README.md.) -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>ftc_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="ftc_discovery_client" is_default_profile="true">
      <rtps>
        <userTransports><transport_id>ftc_udp_loopback</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <!-- the prefix of server id 0: 44.53.<id>.5f.45.50.52.4f.53.49.4d.41 -->
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator><udpv4><address>127.0.0.1</address><port>11811</port></udpv4></locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
