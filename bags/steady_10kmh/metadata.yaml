rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  duration:
    nanoseconds: 311790622
  starting_time:
    nanoseconds_since_epoch: 1797069211650798665
  message_count: 5606
  topics_with_message_count:
    - topic_metadata:
        name: /diagnostics
        type: diagnostic_msgs/msg/DiagnosticArray
        serialization_format: cdr
        offered_qos_profiles:
          - history: unknown
            depth: 0
            reliability: reliable
            durability: volatile
            deadline:
              sec: 9223372036
              nsec: 854775807
            lifespan:
              sec: 9223372036
              nsec: 854775807
            liveliness: automatic
            liveliness_lease_duration:
              sec: 9223372036
              nsec: 854775807
            avoid_ros_namespace_conventions: false
        type_description_hash: RIHS01_5a8a36efb05fb25070fa0fb3810290c0e6cd4862b54a8fb975a1ee8dc55a333e
      message_count: 50
    - topic_metadata:
        name: /panto/contact_loss
        type: panto_msgs/msg/ContactLossEvent
        serialization_format: cdr
        offered_qos_profiles:
          - history: unknown
            depth: 0
            reliability: reliable
            durability: volatile
            deadline:
              sec: 9223372036
              nsec: 854775807
            lifespan:
              sec: 9223372036
              nsec: 854775807
            liveliness: automatic
            liveliness_lease_duration:
              sec: 9223372036
              nsec: 854775807
            avoid_ros_namespace_conventions: false
        type_description_hash: RIHS01_fe82a00d5cb4303d4f16672654b99aa4b11b16e573134d0915688c5fe268ac9b
      message_count: 6
    - topic_metadata:
        name: /panto/contact_stats
        type: panto_msgs/msg/ContactStatistics
        serialization_format: cdr
        offered_qos_profiles:
          - history: unknown
            depth: 0
            reliability: reliable
            durability: volatile
            deadline:
              sec: 9223372036
              nsec: 854775807
            lifespan:
              sec: 9223372036
              nsec: 854775807
            liveliness: automatic
            liveliness_lease_duration:
              sec: 9223372036
              nsec: 854775807
            avoid_ros_namespace_conventions: false
        type_description_hash: RIHS01_dc2ced8c1e63b98f7140feca398b214cd0de4021e28f515eda779826284d14cc
      message_count: 50
    - topic_metadata:
        name: /panto/impact
        type: panto_msgs/msg/ImpactEvent
        serialization_format: cdr
        offered_qos_profiles: []
        type_description_hash: RIHS01_2e80b73520dae0f29db8f10611ea48544e8af0e1aee1a7e8eb2d7d5b156a54ec
      message_count: 7
    - topic_metadata:
        name: /panto/speed_cmd
        type: panto_msgs/msg/SpeedCommand
        serialization_format: cdr
        offered_qos_profiles:
          - history: unknown
            depth: 0
            reliability: reliable
            durability: transient_local
            deadline:
              sec: 9223372036
              nsec: 854775807
            lifespan:
              sec: 9223372036
              nsec: 854775807
            liveliness: automatic
            liveliness_lease_duration:
              sec: 9223372036
              nsec: 854775807
            avoid_ros_namespace_conventions: false
        type_description_hash: RIHS01_4687ab0e8ab20006c0b4f92cae6415a8ce004ca9d0d81dcd42a8fb8db643e315
      message_count: 1
    - topic_metadata:
        name: /panto/state
        type: panto_msgs/msg/PantographState
        serialization_format: cdr
        offered_qos_profiles: []
        type_description_hash: RIHS01_716a954d2e7295e77b9460a547f2c4352b580e82918979b2dfe0ee9c8219c5be
      message_count: 5001
    - topic_metadata:
        name: /clock
        type: rosgraph_msgs/msg/Clock
        serialization_format: cdr
        offered_qos_profiles:
          - history: unknown
            depth: 0
            reliability: reliable
            durability: volatile
            deadline:
              sec: 9223372036
              nsec: 854775807
            lifespan:
              sec: 9223372036
              nsec: 854775807
            liveliness: automatic
            liveliness_lease_duration:
              sec: 9223372036
              nsec: 854775807
            avoid_ros_namespace_conventions: false
        type_description_hash: RIHS01_692f7a66e93a3c83e71765d033b60349ba68023a8c689a79e48078bcb5c58564
      message_count: 491
  compression_format: ''
  compression_mode: ''
  relative_file_paths:
    - steady_10kmh_0.mcap
  files:
    - path: steady_10kmh_0.mcap
      starting_time:
        nanoseconds_since_epoch: 1797069211650798665
      duration:
        nanoseconds: 311790622
      message_count: 5606
  custom_data: ~
  ros_distro: kilted
