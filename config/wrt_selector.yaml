# Parameters of the wrt_selector node (the executive), in the ROS 2 params-file layout:
#   wrt_selector --ros-args --params-file config/wrt_selector.yaml
# `-p name:=value` on the command line overrides a value here. `wrt_selector --help` lists each
# parameter's type, range and meaning; read-only ones can only be set at start.
/**/wrt_selector:
  ros__parameters:
    # The models, as the belief_estimator's (the two must agree: beliefs on another grid are
    # refused). probe = the point robot of a demo scenario; arm = the simulated WAM + BH8's
    # off-line tables.
    model: probe
    # model probe: the scenario whose grid, sensor model, box and probes are used.
    probe_scenario: config/demo.toml
    # model arm: the object (box or pitcher) and the files its models come from, as the
    # belief_estimator's. A path under config/ (as every default here) is read from
    # $WRT_CONFIG_DIR, else the working directory, else the copy built into the binary.
    object: pitcher
    scene: config/scene.toml
    tables: config/tables.toml
    experiment: config/experiment.toml
    wrts_dir: config/wrts
    # model arm: the folder of cached tables; empty = the wrt command line's default
    # ($XDG_CACHE_HOME/wrt, else ~/.cache/wrt). Missing tables are built there first.
    tables_cache: ""
    # robust: the nominal goal WRT until the goal condition holds (Section 3.4);
    # robust-ig: with information gathering (Section 3.6); goal-directed: with the goal-directed
    # information gain; lookahead: a search in belief space ([lookahead] of config/experiment.toml).
    controller: robust-ig
    # Done when P(G) > 1 - delta after a goal trajectory.
    delta: 0.1
    # c in IG - c * FP (nats per unit of failure probability).
    failure_penalty: 1.0
    # Goal WRTs compete on IG - c * FP too when none has the belief in its pre-image (the
    # paper's argmax over every trajectory). The parameter's default is config/experiment.toml's
    # controller.selection.goals_inform (built in); this file states the same (a test checks).
    goals_inform: true
    # Most trajectories executed in one episode.
    max_attempts: 10
    # Frame of the commands' estimated poses and of the statuses.
    frame_id: wam/base_link
    # Subscribers of /wrt/trajectory_command to wait for before the first command (the arm and
    # the belief_estimator), for at most match_timeout seconds; a service or action reply waits
    # as long at most for the caller's reply reader to match (a reply sent before is lost).
    command_subscribers: 2
    match_timeout: 15.0
    # Most seconds from a command to its contact observation, and from that to the belief that
    # includes it; either expiring aborts the episode.
    contact_timeout: 120.0
    belief_timeout: 20.0
    # Start an episode as soon as the first belief arrives (else call ~/start_episode).
    autostart: false
    # Exit after the first episode (status 0 only on success).
    exit_when_done: false
    # Bounds on what the node accepts from the wire (docs/limits.md): most elements in any
    # array of an incoming message, most bytes in any string (longer is refused with a /rosout
    # warning naming the field), and the history depth of the reliable, volatile subscriptions.
    max_array_length: 1000
    max_string_length: 256
    queue_depth: 100
    # Seconds between two reports of this node's status on /diagnostics (a DiagnosticArray for
    # rqt_runtime_monitor; keys and levels in docs/nodes.md), 0 = none, else 0.01 to 60.
    diagnostics_period: 1.0
