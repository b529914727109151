# Parameters of the bag recorder (nodes/src/bag/recorder.rs), in the ROS 2 params-file form:
#   bag_recorder --output BAG --ros-args --params-file config/bag_recorder.yaml
# `-p name:=value` overrides these; the flags --output and --topics win over them, --definitions
# adds to them.
bag_recorder:
  ros__parameters:
    # The bag folder; empty: rosbag2_<unix seconds> in the working directory.
    output: ""
    # Recorded once a publisher of the topic is discovered (its type comes from discovery);
# relative names go under the node's namespace and -r remaps apply.
    topics:
      - /wrt/initial_estimate
      - /wrt/trajectory_command
      - /wrt/contact_observation
      - /wrt/belief
      - /wrt/pose_estimate
      - /wrt/belief_markers
      - /wrt/execution_status
      - /wam/joint_states
      - /wam/pose
      - /bhand/joint_states
      - /robot_description
      - /tf
      - /tf_static
      - /diagnostics
    # Extra .msg folders laid out as PKG/msg/TYPE.msg (a ROS install's share/ works).
    definitions: []
    # A chunk closes at whichever comes first; a SIGKILL loses at most the open chunk.
    chunk_bytes: 1048576
    chunk_messages: 10000
    # Seconds.
    chunk_interval: 1.0
    # Seconds between two reports of this node's status on /diagnostics (a DiagnosticArray for
    # rqt_runtime_monitor; keys and levels in docs/nodes.md), 0 = none, else 0.01 to 60.
    diagnostics_period: 1.0
