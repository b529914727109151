//! The `sim_arm` node's status.

use super::{Health, Level, Status, seconds};
use crate::sim_arm::SimArm;
use crate::topics::{GO_HOME, RESET, TRAJECTORY_COMMAND};

/// The task of the `sim_arm` status (its name is `sim_arm: simulated arm`).
pub const ARM_TASK: &str = "simulated arm";

/// What the `sim_arm` status reads of a [`SimArm`].
#[derive(Debug, Clone, PartialEq)]
pub struct ArmDiagnostics {
    /// The object on the table.
    pub object: String,
    /// The trial (0 at start, one more per reset).
    pub trial: usize,
    /// The command being run (its answer not sent yet).
    pub running: Option<u64>,
    /// Whether the arm moves (running a command or on its way home).
    pub moving: bool,
    /// The command that knocked the object over, since the last reset.
    pub knocked: Option<u64>,
}

impl ArmDiagnostics {
    /// The state of `arm` its status reads.
    pub fn of(arm: &SimArm) -> ArmDiagnostics {
        ArmDiagnostics {
            object: arm.library().object.to_string(),
            trial: arm.trial(),
            running: arm.running_command(),
            moving: arm.moving(),
            knocked: arm.knocked(),
        }
    }
}

/// The `sim_arm` status: `ERROR` while the object lies knocked over (every command fails until
/// `/sim_arm/reset`), `WARN` when messages were refused since the last report, else `OK` with
/// the motion. `health` counts the commands run (handled) and the time from a command's arrival
/// to its answer (latency).
pub fn arm_status(arm: &ArmDiagnostics, health: &Health) -> Status {
    let mut s = Status::new("simulated WAM + BH8-280");
    let motion = match (arm.running, arm.moving) {
        (Some(id), _) => format!("running command {id}"),
        (None, true) => "going home".to_owned(),
        (None, false) => "idle".to_owned(),
    };
    s.summary(Level::Ok, motion.clone());
    s.add("motion", &motion)
        .add("pending commands", usize::from(arm.running.is_some()))
        .add("commands run", health.handled_total())
        .add(
            "last command time (s)",
            health.latency().map_or("none yet".to_owned(), seconds),
        )
        .add("object", &arm.object)
        .add("trial", arm.trial)
        .add(
            "object knocked by command",
            arm.knocked.map_or("none".to_owned(), |id| id.to_string()),
        );
    health.add_refusals(&mut s, &[TRAJECTORY_COMMAND, GO_HOME, RESET]);
    if let Some(id) = arm.knocked {
        s.merge_summary(
            Level::Error,
            format!(
                "the object was knocked over by command {id}: every command fails until {RESET}"
            ),
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnostics::REFUSED_KEY;
    use std::time::Duration;

    fn idle() -> ArmDiagnostics {
        ArmDiagnostics {
            object: "pitcher".into(),
            trial: 0,
            running: None,
            moving: false,
            knocked: None,
        }
    }

    #[test]
    fn idle_running_and_going_home() {
        let h = Health::default();
        let s = arm_status(&idle(), &h);
        assert_eq!((s.level, s.message.as_str()), (Level::Ok, "idle"));
        assert_eq!(s.hardware_id, "simulated WAM + BH8-280");
        assert_eq!(s.value("pending commands"), Some("0"));
        assert_eq!(s.value("last command time (s)"), Some("none yet"));
        assert_eq!(s.value("object knocked by command"), Some("none"));
        assert_eq!(s.value(REFUSED_KEY), Some("0"));
        let running = ArmDiagnostics {
            running: Some(7),
            moving: true,
            ..idle()
        };
        let s = arm_status(&running, &h);
        assert_eq!(s.value("motion"), Some("running command 7"));
        assert_eq!(s.value("pending commands"), Some("1"));
        let home = ArmDiagnostics {
            moving: true,
            ..idle()
        };
        assert_eq!(arm_status(&home, &h).value("motion"), Some("going home"));
    }

    #[test]
    fn the_state_read_off_a_running_arm() {
        use crate::sim_arm::{Settings, Truth, trajectory_command};
        let w = crate::arm_config::testing::world();
        let settings = Settings {
            truth: Truth::Given(wrt::world::Pose2::new(0.55, 0.0, 0.0)),
            estimate: wrt::world::Pose2::new(0.55, 0.0, 0.0),
            level: wrt::experiment::Level::paper()[0],
            level_index: 1,
            noise: w.experiment.noise,
            joint_speed: 20.0,
            rate_hz: 50.0,
            frame_id: "wam/base_link".into(),
        };
        let mut a = SimArm::new(w, settings).unwrap();
        assert_eq!(ArmDiagnostics::of(&a), idle());
        let wrt = a.library().get("handle_grasp").unwrap().clone();
        let e = a.settings().estimate;
        let cmd = trajectory_command(a.simulator(), &wrt, &e, a.table_height(), 9).unwrap();
        a.on_command(&cmd, wrt_msgs::builtin_interfaces::Time::default())
            .unwrap();
        let running = ArmDiagnostics::of(&a);
        assert_eq!((running.running, running.moving), (Some(9), true));
        let s = arm_status(&running, &Health::default());
        assert_eq!(s.value("pending commands"), Some("1"));
        while a.next_step().is_some_and(|step| !step.last) {}
        assert_eq!(ArmDiagnostics::of(&a).running, None, "answered");
        assert!(a.go_home().0);
        let home = ArmDiagnostics::of(&a);
        assert_eq!((home.running, home.moving), (None, true));
        assert_eq!(arm_status(&home, &Health::default()).message, "going home");
    }

    #[test]
    fn a_knocked_object_is_an_error_and_refusals_a_warning() {
        let mut h = Health::default();
        h.handled();
        h.set_latency(Duration::from_millis(2500));
        h.refused(TRAJECTORY_COMMAND);
        let s = arm_status(&idle(), &h);
        assert_eq!(s.level, Level::Warn);
        assert_eq!(s.value("commands run"), Some("1"));
        assert_eq!(s.value("last command time (s)"), Some("2.500"));
        assert_eq!(s.value("refused on /wrt/trajectory_command"), Some("1"));
        let knocked = ArmDiagnostics {
            knocked: Some(3),
            trial: 2,
            ..idle()
        };
        let s = arm_status(&knocked, &h);
        assert_eq!(s.level, Level::Error);
        assert!(s.message.contains("knocked over by command 3"), "{s:?}");
        assert!(s.message.starts_with("1 message(s) refused"), "{s:?}");
        assert_eq!(s.value("object knocked by command"), Some("3"));
        assert_eq!(s.value("trial"), Some("2"));
        h.reported();
        let s = arm_status(&knocked, &h);
        assert_eq!(s.level, Level::Error, "knocked until a reset");
        assert!(s.message.starts_with("the object was knocked"), "{s:?}");
    }
}
