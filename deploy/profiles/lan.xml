<?xml version="1.0" encoding="UTF-8" ?>
<!--
  fluentgrasp — LAN Fast DDS profile (Fast DDS 2.9): the service, the robot and the clients on
  several hosts of one network segment, found by multicast discovery.

  Use:
    FASTRTPS_DEFAULT_PROFILES_FILE=deploy/profiles/lan.xml fluentgrasp-service ...
  or give the file to the service's profile option (participant profile "fluentgrasp");
  fg::client takes it through ClientOptions::profile_file or the variable.

  What is set, and why:
  - Transports: SHM between processes on the same host (32 MiB segments, room for a 640 × 480
    cloud several times over) and UDPv4 between hosts. To keep DDS off some interfaces
    (a second NIC, a VPN), list the ones to use in interfaceWhiteList, e.g.
      <interfaceWhiteList><address>192.168.10.5</address></interfaceWhiteList>
  - Discovery: the default SIMPLE protocol, multicast on 239.255.0.1; the network must carry
    multicast (IGMP snooping set up on managed switches). Where it does not, or across
    subnets, use discovery_server_client.xml instead.
  - Larger socket buffers (4 MiB): a point cloud is a burst of ~75 UDP fragments.
  - Writers publish ASYNCHRONOUSLY, paced by the participant's throughput controller to
    100 MB/s (1 MB per 10 ms period), so a cloud does not flood a 1 Gbit/s link and drown the
    small requests, replies and heartbeats; raise bytesPerPeriod on 10 Gbit/s links.
  - Participant lease 10 s, announced every 2 s. The service's death is noticed faster than
    this through the AUTOMATIC liveliness (1 s) of its writers and its heartbeat.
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
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="fluentgrasp" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>fg_shm</transport_id>
          <transport_id>fg_udp</transport_id>
        </userTransports>
        <sendSocketBufferSize>4194304</sendSocketBufferSize>
        <listenSocketBufferSize>4194304</listenSocketBufferSize>
        <!-- 2.9 reads no flow_controller_descriptor_list from XML yet; this participant-wide
             throughput controller paces every ASYNCHRONOUS writer of the participant. -->
        <throughputController>
          <bytesPerPeriod>1000000</bytesPerPeriod>
          <periodMillisecs>10</periodMillisecs>
        </throughputController>
        <builtin>
          <discovery_config>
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
      <qos>
        <publishMode>
          <kind>ASYNCHRONOUS</kind>
        </publishMode>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="fluentgrasp_reader" is_default_profile="true">
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>
