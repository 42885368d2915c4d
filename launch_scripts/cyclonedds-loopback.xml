<?xml version="1.0" encoding="UTF-8"?>
<!--
  Cyclone DDS loopback-only configuration (E3 of shared/interop.md section 3).
  Select it with CYCLONEDDS_URI=file:///abs/path/launch_scripts/cyclonedds-loopback.xml
  (tests/interop/peers/netns.sh exports that for every process it starts).

  - binds to 127.0.0.1 only and never multicasts;
  - discovers peers by unicast SPDP to 127.0.0.1 on the ports of participant indices 0..32,
    which is where RustDDS (same_host_loopback) and Fast DDS (initialPeersList) listen and send.
  Also run every DDS process inside a private network namespace holding only lo.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>
      <Peers><Peer Address="127.0.0.1"/></Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
