//! The node set's contract: every topic and service name, once.
//!
//! Each node creates its endpoints from its `ENDPOINTS` table (the QoS and type live there, see
//! [`crate::endpoints`]); the names those tables, the replay, the recorder's defaults and the
//! log messages use are these. Absolute names are resolved under the node's namespace and `-r`
//! remaps like any ROS name; `~/` names are under the node's own name.

/// The vision estimate the prior is made from (`geometry_msgs/PoseWithCovarianceStamped`,
/// transient local). Published by `sim_arm` (the vision stand-in); subscribed by the
/// `belief_estimator`.
pub const INITIAL_ESTIMATE: &str = "/wrt/initial_estimate";

/// The executive's commands (`wrt_msgs/TrajectoryCommand`). Published by `wrt_selector`;
/// subscribed by `sim_arm` (which runs them) and the `belief_estimator` (which remembers which
/// WRT was placed where).
pub const TRAJECTORY_COMMAND: &str = "/wrt/trajectory_command";

/// The arm's reading at the end of a command (`wrt_msgs/ContactObservation`). Published by
/// `sim_arm`; subscribed by the `belief_estimator` (the update) and `wrt_selector` (the outcome).
pub const CONTACT_OBSERVATION: &str = "/wrt/contact_observation";

/// The belief over object poses (`wrt_msgs/Belief`, transient local). Published by the
/// `belief_estimator`; subscribed by `wrt_selector`.
pub const BELIEF: &str = "/wrt/belief";

/// The belief's mean and covariance (`geometry_msgs/PoseWithCovarianceStamped`, transient
/// local). Published by the `belief_estimator`, for ROS tools (RViz).
pub const POSE_ESTIMATE: &str = "/wrt/pose_estimate";

/// The belief's marker spheres (`visualization_msgs/MarkerArray`, transient local). Published by
/// the `belief_estimator`, for RViz.
pub const BELIEF_MARKERS: &str = "/wrt/belief_markers";

/// The executive's statuses, one per decision and one at the end (`wrt_msgs/ExecutionStatus`,
/// transient local). Published by `wrt_selector`, for the launch script and a watcher.
pub const EXECUTION_STATUS: &str = "/wrt/execution_status";

/// The service that starts an episode (`std_srvs/Trigger`), under the node's name. Served by
/// `wrt_selector`; called by the launch script or a user.
pub const START_EPISODE: &str = "~/start_episode";

/// One grasp episode as a ROS 2 action (`wrt_msgs/action/ExecuteGrasp`): goal, one feedback per
/// decision, result; cancelable. Served by `wrt_selector` under its name; called by a user's
/// action client (`ros2 action send_goal`, rclpy's `ActionClient`).
pub const EXECUTE_GRASP: &str = "~/execute_grasp";

/// The WAM's joint states, the seven arm joints (`sensor_msgs/JointState`), as the real driver
/// names the topic. Published by `sim_arm`, for ROS tools and the recorder.
pub const WAM_JOINT_STATES: &str = "/wam/joint_states";

/// The hand's joint states, every hand joint of the URDF (`sensor_msgs/JointState`), as the real
/// driver names the topic. Published by `sim_arm`, for ROS tools and the recorder.
pub const BHAND_JOINT_STATES: &str = "/bhand/joint_states";

/// The tool frame in the base frame (`geometry_msgs/PoseStamped`). Published by `sim_arm`, for
/// ROS tools and the recorder.
pub const WAM_POSE: &str = "/wam/pose";

/// The URDF of the robot `sim_arm` simulates (`std_msgs/String`, transient local), as
/// `robot_state_publisher` publishes it: what RViz's RobotModel and Foxglove's URDF panel read.
/// Published by `sim_arm`.
pub const ROBOT_DESCRIPTION: &str = "/robot_description";

/// tf2's moving frames (`tf2_msgs/TFMessage`): the links behind the robot's moving joints,
/// stamped as the joint states they come from, published by `sim_arm`; the most likely object
/// pose `wrt/object_estimate`, published by the `belief_estimator`.
pub const TF: &str = "/tf";

/// tf2's fixed frames (`tf2_msgs/TFMessage`, transient local, all in one message): the links
/// behind the robot's fixed joints. Published by `sim_arm`.
pub const TF_STATIC: &str = "/tf_static";

/// Back to the home posture (`std_srvs/Trigger`), as the real driver names the service. Served
/// by `sim_arm`.
pub const GO_HOME: &str = "/wam/go_home";

/// A new trial: a new hidden true pose, the object standing, the arm at home
/// (`std_srvs/Trigger`). Served by `sim_arm`; called by the launch script between trials.
pub const RESET: &str = "/sim_arm/reset";

/// Each node's health, about once a second (`diagnostic_msgs/DiagnosticArray`, one
/// `DiagnosticStatus` per node, as ROS 2's diagnostic_updater publishes it; docs/nodes.md lists
/// the keys and levels). Published by every node of the set (`sim_arm`, `belief_estimator`,
/// `wrt_selector`, `bag_recorder`), for rqt_runtime_monitor, a diagnostic aggregator or a
/// recorder.
pub const DIAGNOSTICS: &str = "/diagnostics";

/// The log topic ros2-client creates for every node (`rcl_interfaces/msg/Log`).
pub const ROSOUT: &str = "/rosout";

/// The parameter change topic ros2-client creates for every node
/// (`rcl_interfaces/msg/ParameterEvent`).
pub const PARAMETER_EVENTS: &str = "/parameter_events";

/// The simulated time a simulator publishes (`rosgraph_msgs/msg/Clock`); ros2-client reads it on
/// every node for `use_sim_time`.
pub const CLOCK: &str = "/clock";
