# Parameters of the belief_estimator node, in the ROS 2 params-file layout:
#   belief_estimator --ros-args --params-file config/belief_estimator.yaml
# `-p name:=value` on the command line overrides a value here. `belief_estimator --help` lists
# each parameter's type, range and meaning; read-only ones can only be set at start.
/**/belief_estimator:
  ros__parameters:
    # The models behind the estimator: probe = the point robot of a demo scenario; arm = the
    # simulated WAM + BH8's off-line tables (what sim_arm or a real WAM adapter reports).
    model: probe
    # model probe: the scenario whose grid, sensor model, box and probes are used. A path under
    # config/ (as every default here) is read from $WRT_CONFIG_DIR, else the working directory,
    # else the copy built into the binary, so the node runs from any directory.
    probe_scenario: config/demo.toml
    # model arm: the object (box or pitcher) and the files its models come from (found as
    # probe_scenario): the table and nominal pose, the tables' grid and sensor model, the belief
    # grid and prune_below, the folder of the WRT libraries.
    object: pitcher
    scene: config/scene.toml
    tables: config/tables.toml
    experiment: config/experiment.toml
    wrts_dir: config/wrts
    # model arm: the folder of cached tables; empty = the wrt command line's default
    # ($XDG_CACHE_HOME/wrt, else ~/.cache/wrt). Missing tables are built there first (about 6
    # minutes for the pitcher on the shipped 81 x 81 x 121 grid, 2 cores; `wrt tables --object
    # NAME` builds them ahead of time).
    tables_cache: ""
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
    # Bounds on what the node accepts from the wire (docs/limits.md): most elements in any
    # array of an incoming message, most bytes in any string (longer is refused with a /rosout
    # warning naming the field), and the history depth of the reliable, volatile subscriptions.
    max_array_length: 1000
    max_string_length: 256
    queue_depth: 100
    # Seconds between two reports of this node's status on /diagnostics (a DiagnosticArray for
    # rqt_runtime_monitor; keys and levels in docs/nodes.md), 0 = none, else 0.01 to 60.
    diagnostics_period: 1.0
