<?xml version="1.0" encoding="UTF-8"?>
<!--
  naostack QoS and participant profiles (DESIGN.md §5, §7). Code chooses profiles by name;
  values live only here.
  Participants:  loopback (robot-local: SHM and 127.0.0.1 only, its sockets bound to 127.0.0.1;
                           on the NAO every process that needs no one off the robot, hal_nao
                           and the camera first; tests, tools and the sim everywhere)
                 robot    (network, team-facing: SHM between services, UDP to the peers named in
                           config; only the processes whose output the laptop shows)
  A stack file names the profile per process (config/stacks/robot.yaml); test_stack_profiles
  checks that no reader of an actuator topic (nao/joint_command, nao/leds) is on a network profile.
  Endpoints:     realtime, image, control, logging, health, latched (each a writer and a reader)
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <!-- UDP on loopback only, big socket buffers so a 600 KiB image does not stall. -->
      <transport_descriptor>
        <transport_id>udp_loopback</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
        <maxInitialPeersRange>64</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
      <!-- UDP on every interface, for the robot talking to the team laptop (peers from config). -->
      <transport_descriptor>
        <transport_id>udp_team</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
        <maxInitialPeersRange>16</maxInitialPeersRange>
      </transport_descriptor>
      <!-- Shared memory with a segment larger than the largest sample (a 614400-byte image). -->
      <transport_descriptor>
        <transport_id>shm_big</transport_id>
        <type>SHM</type>
        <segment_size>16777216</segment_size>
        <port_queue_capacity>512</port_queue_capacity>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="loopback">
      <rtps>
        <name>naostack</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>shm_big</transport_id>
          <transport_id>udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
            <initialAnnouncements>
              <count>5</count>
              <period><nanosec>100000000</nanosec></period>
            </initialAnnouncements>
          </discovery_config>
          <!-- Unicast only: no multicast locator is announced or used. -->
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>

    <participant profile_name="robot">
      <rtps>
        <name>naostack</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>shm_big</transport_id>
          <transport_id>udp_team</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
          <!-- No multicast (unreliable on competition Wi-Fi); the runtime adds the peers of
               config/robots.yaml (or NAOSTACK_PEERS) to the initial peers. -->
          <!-- Every interface, and loopback named as well: Fast DDS leaves 127.0.0.1 out of "any"
               when the host has another interface, and the robot's local services (loopback
               profile) can only reach 127.0.0.1. -->
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>0.0.0.0</address></udpv4></locator>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
        <!-- Resource limits (issue 23): a flood of foreign participants cannot grow this
             process without bound. A team is 6 robots x 7 participants plus the laptop's tools
             (under 60); beyond 128 a new participant is ignored until one leaves. Each remote
             participant holds at most 64 readers and 64 writers (the logger has 20), at most 4
             unicast locators, and small user data, partitions and properties. -->
        <allocation>
          <remote_locators>
            <max_unicast_locators>4</max_unicast_locators>
            <max_multicast_locators>1</max_multicast_locators>
          </remote_locators>
          <total_participants><initial>16</initial><maximum>128</maximum><increment>16</increment></total_participants>
          <total_readers><initial>8</initial><maximum>64</maximum><increment>8</increment></total_readers>
          <total_writers><initial>8</initial><maximum>64</maximum><increment>8</increment></total_writers>
          <max_partitions>256</max_partitions>
          <max_user_data>256</max_user_data>
          <max_properties>2048</max_properties>
        </allocation>
      </rtps>
    </participant>

    <!-- realtime: perception and sensors. Only the newest sample matters; a late one is useless. -->
    <data_writer profile_name="realtime">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><nanosec>100000000</nanosec></period></deadline>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="realtime">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><nanosec>100000000</nanosec></period></deadline>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- sensors: nao/sensors, written by hal_nao's LoLA cycle. realtime without the deadline:
         Fast DDS 2.9 restarts a writer's deadline timer inside every write(), taking the lock of
         the participant's event thread on the 12 ms cycle path (a blocking DDS call there), which
         bench_hal measured as a 1.4-3x higher frame-in -> published p99 (docs/benchmarks.md, hal).
         hal_nao counts lost frames and body disconnects itself,
         and health watches the rate of nao/sensors, so a deadline would add nothing. -->
    <data_writer profile_name="sensors">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="sensors">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- image: camera frames, shared zero-copy between processes on the robot. -->
    <data_writer profile_name="image">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="image">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_reader>

    <!-- image_copy: images without data-sharing (through the SHM transport, copied): the
         baseline bench_transport compares the image profile against. -->
    <data_writer profile_name="image_copy">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="image_copy">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_reader>

    <!-- control: joint and LED commands. Must arrive; a command older than a cycle is stale. -->
    <data_writer profile_name="control">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="control">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- logging: best effort keep-last-N reader matches every writer and never slows one down;
         writers (thumbnails, logger status) are asynchronous and flow-controlled (the controller
         is in flow_controllers.yaml: Fast DDS 2.9 cannot describe flow controllers in XML). -->
    <data_writer profile_name="logging">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode>
          <kind>ASYNCHRONOUS</kind>
        </publishMode>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="logging">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- health: team health over Wi-Fi. Liveliness tells the laptop a robot is gone within 3 s;
         a sample older than 2 s is dropped rather than shown as current. -->
    <data_writer profile_name="health">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>3</sec></lease_duration>
          <announcement_period><nanosec>500000000</nanosec></announcement_period>
        </liveliness>
        <lifespan><duration><sec>2</sec></duration></lifespan>
        <publishMode>
          <kind>ASYNCHRONOUS</kind>
        </publishMode>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="health">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>3</sec></lease_duration>
        </liveliness>
        <lifespan><duration><sec>2</sec></duration></lifespan>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- latched: game state; a late joiner gets the last value. -->
    <data_writer profile_name="latched">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="latched">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>
