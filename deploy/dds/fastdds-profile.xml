<?xml version="1.0" encoding="UTF-8"?>
<!-- Fast DDS profile matching riderless's default network (`--network configured` with the
     default --interface 127.0.0.1 and --peers 127.0.0.1): UDPv4 on loopback only (no shared
     memory, which cannot reach Cyclone DDS), no multicast, unicast discovery to the RTPS
     well-known ports of participant ids 0..15 on 127.0.0.1. With it, a stock Fast DDS
     participant (Fast DDS Monitor, fastdds tools, a program of your own) finds the services:
       FASTRTPS_DEFAULT_PROFILES_FILE=$PWD/deploy/dds/fastdds-profile.xml your-tool
     and a riderless service told `--network vendor` behaves as with its defaults. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>riderless_udp_loopback</transport_id>
      <type>UDPv4</type>
      <interfaceWhiteList>
        <address>127.0.0.1</address>
      </interfaceWhiteList>
      <!-- Initial peers without a port are probed on participant ids 0..maxInitialPeersRange-1. -->
      <maxInitialPeersRange>16</maxInitialPeersRange>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="riderless_default_network" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>riderless_udp_loopback</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
      <builtin>
        <!-- An explicit unicast metatraffic locator replaces the multicast one. -->
        <metatrafficUnicastLocatorList>
          <locator>
            <udpv4>
              <address>127.0.0.1</address>
            </udpv4>
          </locator>
        </metatrafficUnicastLocatorList>
        <initialPeersList>
          <locator>
            <udpv4>
              <address>127.0.0.1</address>
            </udpv4>
          </locator>
        </initialPeersList>
      </builtin>
      <defaultUnicastLocatorList>
        <locator>
          <udpv4>
            <address>127.0.0.1</address>
          </udpv4>
        </locator>
      </defaultUnicastLocatorList>
    </rtps>
  </participant>
</profiles>
