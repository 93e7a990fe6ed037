<?xml version="1.0" encoding="UTF-8" ?>
<!--
  fluentgrasp — localhost-only Fast DDS profile (Fast DDS 2.9).

  Everything stays on this host: shared memory (SHM) for the data, UDPv4 bound to 127.0.0.1
  only for discovery and as a fallback. Nothing is sent to or accepted from the network, so
  tests and a single-machine demo cannot disturb, or be disturbed by, other DDS users.

  Use:
    FASTRTPS_DEFAULT_PROFILES_FILE=deploy/profiles/localhost.xml fluentgrasp-service ...
  or give the file to the service's profile option (it then uses the participant profile
  "fluentgrasp"); fg::client takes it through ClientOptions::profile_file or the variable.

  What is set, and why:
  - SHM segment 32 MiB per participant (Fast DDS default 512 KiB): a 640 × 480 = 307,200-point
    cloud is 4.9 MB at 16 bytes per point and 9.8 MB at 32 (x y z + rgb + padding); the segment
    holds it several times over. Segments live in /dev/shm; `fastdds shm clean` removes those
    of processes that died.
  - The loopback interface carries no multicast on Linux, so discovery is unicast: the initial
    peers are 127.0.0.1 with the well-known ports of participant ids 0 to 31
    (maxInitialPeersRange), i.e. up to 32 participants per domain on this host.
  - Participant lease 5 s (default 20 s), announced every 1 s: a participant that died
    is forgotten sooner. The service's death itself is noticed faster than this, through the
    AUTOMATIC liveliness (1 s) of its writers and its heartbeat.
  - Writers and readers: payloads preallocated and reallocated when a sample is larger
    (unbounded sequences: clouds, trajectories).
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
        <port_queue_capacity>512</port_queue_capacity>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>fg_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="fluentgrasp" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>fg_shm</transport_id>
          <transport_id>fg_udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <leaseDuration>
              <sec>5</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>1</sec>
            </leaseAnnouncement>
          </discovery_config>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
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
