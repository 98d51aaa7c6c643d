<?xml version="1.0" encoding="UTF-8"?>
<!--
  Cyclone DDS configuration for loopback runs: every Cart-O-matic process on one
  machine (simulator, nodes, GCS, ddsperf, cyclonedds tools) on the lo interface.
  Multicast discovery on lo works for any number of processes; unicast-only
  discovery caps a domain at about 10 (MaxAutoParticipantIndex). Shared memory
  (iceoryx, built into Debian's libddsc) stays off.

  The project's executables generate the same settings themselves
  (shared/dds/participant.cpp); this file is for other DDS tools and for
  overrides:  CYCLONEDDS_URI=file://$PWD/deploy/cyclonedds.xml
  The domain id comes from the process (CARTOMATIC_DDS_DOMAIN), not from here.
  See docs/protocol.md, "Configuration".
-->
<CycloneDDS xmlns="https://cdds.io/config"
            xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
            xsi:schemaLocation="https://cdds.io/config https://raw.githubusercontent.com/eclipse-cyclonedds/cyclonedds/releases/0.10.x/etc/cyclonedds.xsd">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo" multicast="true"/>
      </Interfaces>
      <AllowMulticast>true</AllowMulticast>
    </General>
    <SharedMemory>
      <Enable>false</Enable>
    </SharedMemory>
    <Tracing>
      <Verbosity>none</Verbosity>
    </Tracing>
  </Domain>
</CycloneDDS>
