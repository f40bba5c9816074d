<?xml version="1.0" encoding="UTF-8"?>
<!-- explica's default Cyclone DDS 0.10.x config (used when CYCLONEDDS_URI is not set):
     loopback only, no multicast, unicast discovery via the peer list.  A copy of
     shared/dds/cyclonedds-loopback.xml plus a short participant lease, so that a killed
     process is noticed in seconds (the default is 10 s) and a reader never waits long for a
     writer that is gone. -->
<CycloneDDS xmlns="https://cdds.io/config"
            xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
            xsi:schemaLocation="https://cdds.io/config https://raw.githubusercontent.com/eclipse-cyclonedds/cyclonedds/releases/0.10.x/etc/cyclonedds.xsd">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <!-- unicast discovery needs ports that peers can guess: participant index auto,
           and the peer list is probed on ports for index 0..MaxAutoParticipantIndex -->
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
      <LeaseDuration>3 s</LeaseDuration>
    </Discovery>
    <Tracing>
      <Verbosity>warning</Verbosity>
      <OutputFile>stderr</OutputFile>
    </Tracing>
  </Domain>
</CycloneDDS>
