<?xml version="1.0" encoding="UTF-8" ?>
<!-- Cyclone DDS pinned to loopback, multicast on (tests run in a loopback-only namespace). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo" multicast="true" />
      </Interfaces>
      <AllowMulticast>true</AllowMulticast>
    </General>
  </Domain>
</CycloneDDS>
