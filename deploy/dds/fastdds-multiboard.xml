<?xml version="1.0" encoding="UTF-8"?>
<!-- Fast DDS 2.9, several boards without multicast (DDS-NOTES.md, measured over a veth pair):
     builtin transports off, UDPv4 on this board's address only, unicast metatraffic and user
     locators on that address, initial peers = every board (self included), range 20.
     Written for board A = 10.200.0.1 with board B = 10.200.0.2: on board B swap the addresses
     in <interfaceWhiteList> and the unicast locators (the peer list stays the same). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>digitus_udp_board</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>10.200.0.1</address>
        </interfaceWhiteList>
        <maxInitialPeersRange>20</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="digitus_participant">
      <rtps>
        <name>digitus</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>digitus_udp_board</transport_id>
        </userTransports>
        <defaultUnicastLocatorList>
          <locator><udpv4><address>10.200.0.1</address></udpv4></locator>
        </defaultUnicastLocatorList>
        <builtin>
          <!-- SPDP every 250 ms, not 3 s: a late joiner can otherwise wait for this participant's
               next periodic announcement (up to 3 s; docs/realtime.md "Start order and late
               joiners"). The built-in settings of nodes/bus do the same. -->
          <discovery_config>
            <leaseAnnouncement><sec>0</sec><nanosec>250000000</nanosec></leaseAnnouncement>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>10.200.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>10.200.0.1</address></udpv4></locator>
            <locator><udpv4><address>10.200.0.2</address></udpv4></locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
