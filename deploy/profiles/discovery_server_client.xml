<?xml version="1.0" encoding="UTF-8" ?>
<!--
  fluentgrasp — a participant discovered through the Fast DDS Discovery Server (Fast DDS 2.9):
  use it for the service, the robot and every client when the server of
  discovery_server.xml is running.

  Use:
    FASTRTPS_DEFAULT_PROFILES_FILE=deploy/profiles/discovery_server_client.xml fluentgrasp-service
  or give the file to the service's profile option (participant profile "fluentgrasp");
  fg::client takes it through ClientOptions::profile_file or the variable.

  What is set:
  - discoveryProtocol CLIENT: no multicast; the participant announces itself to the server
    only and learns from it the participants whose endpoints match its own.
  - The server: prefix 44.53.00.5f.45.50.52.4f.53.49.4d.41 at UDPv4 127.0.0.1:11811. For a
    LAN, replace 127.0.0.1 with the server host's address (as in discovery_server.xml).
  - The default transports (SHM on one host, UDPv4 between hosts); SHM segments of 32 MiB for
    point clouds, as in localhost.xml.
  - Domain: the server runs in domain 0; keep the service's and the clients' domain at 0. The
    domain id does not separate two systems sharing one server: give each its own server.
  The endpoints' reliability, history, durability and liveliness are set by the code (the
  request/reply protocol depends on them) and are not taken from this file.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>fg_shm</transport_id>
        <type>SHM</type>
        <segment_size>33554432</segment_size>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>fg_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="fluentgrasp" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>fg_shm</transport_id>
          <transport_id>fg_udp</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator>
                    <udpv4>
                      <address>127.0.0.1</address>
                      <port>11811</port>
                    </udpv4>
                  </locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
            <leaseDuration>
              <sec>10</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>2</sec>
            </leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <data_writer profile_name="fluentgrasp_writer" is_default_profile="true">
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="fluentgrasp_reader" is_default_profile="true">
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>
