<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS configuration matching riderless's default network (`--network configured`
     with the default --interface 127.0.0.1 and --peers 127.0.0.1): loopback only, no
     multicast, unicast discovery to the RTPS well-known ports of participant indices 0..15.
     With it, a stock Cyclone DDS participant (ddsperf, a program of your own, PlotJuggler's
     DDS plugin) finds the services:
       CYCLONEDDS_URI=file://$PWD/deploy/dds/cyclonedds.xml your-tool
     and a riderless service told `--network vendor` behaves as with its defaults. To reach
     services on other hosts, put this host's address in NetworkInterface and one Peer per
     host (deploy/README.md). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>15</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
