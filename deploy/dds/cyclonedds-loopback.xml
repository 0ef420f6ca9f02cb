<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS 0.10, loopback only (DDS-NOTES.md): lo only, no multicast, unicast discovery
     through 127.0.0.1 with up to 32 participants on the host.
     Use: any node with  dds-profile deploy/dds/{vendor}-loopback.xml  (or DIGITUS_DDS_PROFILE).
     The bus passes this text to dds_create_domain; it is not read from CYCLONEDDS_URI. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
