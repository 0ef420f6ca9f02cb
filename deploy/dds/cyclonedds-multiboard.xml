<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS 0.10, several boards without multicast (DDS-NOTES.md, measured over a veth
     pair): this board's address as the only interface, multicast off, unicast discovery with
     Peers = every board (self included).
     Written for board A = 10.200.0.1 with board B = 10.200.0.2: on board B change the
     NetworkInterface address (the peer list stays the same). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="10.200.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <!-- Re-announce every second (default 30 s) so that a board that boots later, or a
           first announcement lost while a link comes up, is found within a second. -->
      <SPDPInterval>1s</SPDPInterval>
      <MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="10.200.0.1"/>
        <Peer address="10.200.0.2"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
