<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS participant defaults for every process of the graph (auv_common/dds.py points
  FASTRTPS_DEFAULT_PROFILES_FILE here unless the user names a profile of their own).

  Why: the graph's six participants start within a second of each other on loopback. With Fast
  DDS's default initial announcements (5, 100 ms apart) bringup saw some nodes only at their next
  lease announcement, 3 s later: start to release took 4.3-4.9 s on an idle 2-core machine. Announcing
  for 3 s (60 x 50 ms) lets every participant find every other as soon as it exists: 1.6-2.1 s.
  Only discovery timing changes; rmw_fastrtps still applies ROS_AUTOMATIC_DISCOVERY_RANGE and the
  domain on top of this profile.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="auv_fast_discovery" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <initialAnnouncements>
            <count>60</count>
            <period><sec>0</sec><nanosec>50000000</nanosec></period>
          </initialAnnouncements>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
</profiles>
