<?xml version="1.0" encoding="UTF-8" ?>
<!--
  fluentgrasp — the Fast DDS Discovery Server (Fast DDS 2.9), for networks without multicast,
  across subnets, or with many participants. The server only brokers discovery; the data
  still flows directly between the service, the robot and the clients. Every participant
  uses discovery_server_client.xml, which points at this server.

  Run (fastdds-tools), on the host named in both files:
    fastdds discovery -x deploy/profiles/discovery_server.xml
  (or: fast-discovery-server -x deploy/profiles/discovery_server.xml)

  What is set:
  - The server's GUID prefix 44.53.00.5f.45.50.52.4f.53.49.4d.41, the one `fastdds discovery
    -i 0` would use; clients name the server by it.
  - It listens on UDPv4 127.0.0.1:11811. For a LAN, replace 127.0.0.1 with the address of
    this host (here and in discovery_server_client.xml), or 0.0.0.0 for all interfaces here.
  - Domains: with a discovery server the domain id does not separate systems (Fast DDS 2.9
    matches the server's clients whatever their domain: measured, a service on domain 205 was
    listed by `fluentgrasp status --domain 0`). Keep everyone at domain 0, and give each
    system its own server (another GUID prefix and port, in both files).
  - A second, redundant server is another copy of this profile with its own prefix (e.g.
    ...4d.42) and port; list both in the clients' discoveryServersList.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="fluentgrasp_discovery_server" is_default_profile="true">
      <domainId>0</domainId>
      <rtps>
        <prefix>44.53.00.5f.45.50.52.4f.53.49.4d.41</prefix>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SERVER</discoveryProtocol>
            <leaseDuration>
              <sec>10</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>2</sec>
            </leaseAnnouncement>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
                <port>11811</port>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
