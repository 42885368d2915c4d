<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS 2.9 loopback-only default profile (shared/fastdds.md section 3).
  Select it with FASTRTPS_DEFAULT_PROFILES_FILE=/abs/path/tests/interop/peers/fastdds_loopback.xml
  (Fast DDS 2.9 ignores FASTDDS_DEFAULT_PROFILES_FILE; tests/interop/peers/netns.sh exports the right one).

  - only a UDPv4 transport restricted to 127.0.0.1 (no SHM, no builtin transports);
  - metatraffic and user traffic on 127.0.0.1 unicast locators only: no multicast socket;
  - SPDP by unicast to 127.0.0.1 for the default range of participant ids.
  Also run every DDS process inside a private network namespace holding only lo.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>udp_lo</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="lo_only" is_default_profile="true">
      <rtps>
        <name>fdds_peer</name>
        <userTransports><transport_id>udp_lo</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
        <defaultUnicastLocatorList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </defaultUnicastLocatorList>
      </rtps>
    </participant>
  </profiles>
</dds>
