# Parameters of the sim_arm node (the simulated WAM + BH8), in the ROS 2 params-file layout:
#   sim_arm --ros-args --params-file config/sim_arm.yaml
# `-p name:=value` on the command line overrides a value here. `sim_arm --help` lists each
# parameter's type, range and meaning; read-only ones can only be set at start.
/**/sim_arm:
  ros__parameters:
    # The object (box or pitcher) and the files the simulation comes from (a path under config/
    # is read from $WRT_CONFIG_DIR, else the working directory, else the copy built into the
    # binary): the table and nominal pose, the tables file (checked; its
    # observation quanta are the estimator's), the belief grid and the reporting noise, the
    # folder of the WRT libraries (the preshape of a command without hand joints).
    object: pitcher
    scene: config/scene.toml
    tables: config/tables.toml
    experiment: config/experiment.toml
    wrts_dir: config/wrts
    # The hidden true pose: drawn around the estimate at the level with this seed (each
    # /sim_arm/reset draws the next trial); -1 = true_x, true_y, true_theta (m, m, rad; by
    # default the nominal pose of config/scene.toml). Read again on every reset.
    sample_seed: 0
    # The paper's uncertainty level, 1 (1 cm, 3 deg) to 4 (5 cm, 30 deg): the spread of the
    # draws and the covariance of the published /wrt/initial_estimate.
    level: 1
    # The vision estimate: the scene's nominal pose, or estimate_x, estimate_y, estimate_theta
    # (m, m, rad; by default the nominal pose as well).
    estimate_from_scene: true
    # Seed of the noise on what the arm reports (sigmas from the experiment file).
    noise_seed: 0
    # Joint states and tool pose rate (Hz) and the played-back joint speed (rad/s).
    joint_state_rate_hz: 50.0
    joint_speed: 1.0
    # Frame of /wam/pose, the contact observations and the initial estimate.
    frame_id: wam/base_link
    # Debug, simulation only: also publish the hidden true object pose on /tf as the frame
    # sim/object_true under frame_id, to compare with the estimate's wrt/object_estimate in RViz
    # or Foxglove (docs/visualise.md). Off: no topic carries the true pose.
    debug_true_pose_frame: false
    # Bounds on what the node accepts from the wire (docs/limits.md): most elements in any
    # array of an incoming message, most bytes in any string (longer is refused with a /rosout
    # warning naming the field), and the history depth of the reliable, volatile subscriptions.
    max_array_length: 1000
    max_string_length: 256
    queue_depth: 100
    # Seconds between two reports of this node's status on /diagnostics (a DiagnosticArray for
    # rqt_runtime_monitor; keys and levels in docs/nodes.md), 0 = none, else 0.01 to 60.
    diagnostics_period: 1.0
