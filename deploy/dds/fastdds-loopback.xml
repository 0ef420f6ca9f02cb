<?xml version="1.0" encoding="UTF-8"?>
<!-- Fast DDS 2.9, loopback only (DDS-NOTES.md): no builtin transports (no shared memory, no
     multicast on every interface), UDPv4 on 127.0.0.1 only, initial peer 127.0.0.1 covering 32
     participant ids (the default 4 never discovers a fifth participant).
     Use: any node with  dds-profile deploy/dds/{vendor}-loopback.xml  (or DIGITUS_DDS_PROFILE).
     The bus creates its participant from the profile named "digitus_participant"; topic QoS
     comes from the topic table in code (nodes/bus/src/topics.cpp), not from this file. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>digitus_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="digitus_participant">
      <rtps>
        <name>digitus</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>digitus_udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <!-- SPDP every 250 ms, not 3 s: a late joiner can otherwise wait for this participant's
               next periodic announcement (up to 3 s; docs/realtime.md "Start order and late
               joiners"). The built-in settings of nodes/bus do the same. -->
          <discovery_config>
            <leaseAnnouncement><sec>0</sec><nanosec>250000000</nanosec></leaseAnnouncement>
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
  </profiles>
</dds>
