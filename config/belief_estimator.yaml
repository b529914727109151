# Parameters of the belief_estimator node, in the ROS 2 params-file layout:
#   belief_estimator --ros-args --params-file config/belief_estimator.yaml
# `-p name:=value` on the command line overrides a value here. `belief_estimator --help` lists
# each parameter's type, range and meaning; read-only ones can only be set at start.
/**/belief_estimator:
  ros__parameters:
    # The models behind the estimator: probe = the point robot of a demo scenario.
    model: probe
    # model probe: the scenario whose grid, sensor model, box and probes are used (a path
    # relative to the working directory).
    probe_scenario: config/demo.toml
    # Frame of /wrt/belief, /wrt/pose_estimate and /wrt/belief_markers.
    frame_id: wam/base_link
    # Most marker spheres (the most probable cells first).
    max_markers: 500
    # Diameter of the most probable cell's sphere (m).
    marker_diameter: 0.01
    # Height of a sphere per radian of its cell's theta (m/rad).
    marker_theta_height: 0.1
    # Most unanswered trajectory commands remembered.
    max_pending_commands: 1000
