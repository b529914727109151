//! `wrt render scene`: a picture of the arm, the hand and the object, from above and the side.

use anyhow::{Result, bail};
use clap::{Args as ClapArgs, Subcommand};
use nalgebra::Point3;
use std::path::PathBuf;
use wrt::render::{self, Item, ItemKind, RenderOptions};
use wrt::robot::{ARM_DOF, HandConfig, Robot, Surface};
use wrt::world::{Object, Pose2, Scene, Table};

/// What to render.
#[derive(Subcommand)]
pub enum Command {
    /// The WAM and Barrett Hand at given joint angles next to an object on the table.
    Scene(SceneArgs),
    /// The observation function of one WRT as a matrix (the paper's Figure 1): rows true poses,
    /// columns estimated poses, with each run's tool path and where it stopped.
    Omega(OmegaArgs),
}

/// Arguments of `wrt render omega`.
#[derive(ClapArgs)]
pub struct OmegaArgs {
    /// The object (`box`, `pitcher`); its library is the shipped config/wrts/<object>.toml.
    #[arg(long)]
    object: String,
    /// The WRT of the library to draw.
    #[arg(long)]
    wrt: String,
    /// The poses compared are the nominal one and this far to either side along x, metres.
    #[arg(long, default_value_t = 0.03)]
    offset: f64,
    /// The PNG to write.
    #[arg(long)]
    out: PathBuf,
}

/// Arguments of `wrt render scene`.
#[derive(ClapArgs)]
pub struct SceneArgs {
    /// A shipped object (`box`, `pitcher`) or an object definition file.
    #[arg(long, default_value = "pitcher")]
    object: String,
    /// The seven arm joint angles, radians, base first (default: the HOME posture).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    joints: Option<Vec<f64>>,
    /// The hand: spread, then the proximal angles of F1, F2, F3, radians.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    hand: Option<Vec<f64>>,
    /// The object's pose on the table: x, y (metres), theta (radians); default from the scene.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pose: Option<Vec<f64>>,
    /// A scene file for the table (default: the shipped `config/scene.toml`).
    #[arg(long)]
    scene: Option<PathBuf>,
    /// Show only the region around the hand and object instead of the whole table.
    #[arg(long)]
    close_up: bool,
    /// The PNG to write.
    #[arg(long)]
    out: PathBuf,
}

/// Arguments of `wrt render`.
#[derive(ClapArgs)]
pub struct Args {
    #[command(subcommand)]
    command: Command,
}

/// Runs `wrt render ...`.
pub fn run(args: &Args) -> Result<()> {
    match &args.command {
        Command::Scene(a) => scene(a),
        Command::Omega(a) => omega(a),
    }
}

fn fixed<const N: usize>(what: &str, values: &[f64]) -> Result<[f64; N]> {
    let out: [f64; N] = values.try_into().map_err(|_| {
        anyhow::anyhow!(
            "--{what} needs {N} comma-separated numbers, got {}",
            values.len()
        )
    })?;
    if let Some(v) = out.iter().find(|v| !v.is_finite()) {
        bail!("--{what}: {v} is not a finite number");
    }
    Ok(out)
}

fn scene(a: &SceneArgs) -> Result<()> {
    let robot = Robot::wam_bh8();
    let q = match &a.joints {
        Some(v) => fixed::<ARM_DOF>("joints", v)?.into(),
        None => wrt::robot::home(),
    };
    if !robot.within_limits(&q) {
        let (lo, hi) = robot.arm_limits();
        let i = (0..ARM_DOF)
            .find(|&i| q[i] < lo[i] || q[i] > hi[i])
            .unwrap_or(0);
        bail!(
            "--joints: joint `{}` = {} is outside its limits [{}, {}]",
            robot.arm_joint_names()[i],
            q[i],
            lo[i],
            hi[i]
        );
    }
    let hand = match &a.hand {
        Some(v) => {
            let [spread, f1, f2, f3] = fixed::<4>("hand", v)?;
            HandConfig {
                spread,
                proximal: [f1, f2, f3],
            }
        }
        None => HandConfig::OPEN,
    };
    let config = crate::shipped::scene_config(a.scene.as_deref())?;
    let pose = match &a.pose {
        Some(v) => {
            let [x, y, theta] = fixed::<3>("pose", v)?;
            Pose2::new(x, y, theta)
        }
        None => config.pose,
    };
    let table = Table::try_from(config.table)?;
    let scene = Scene::new(table, Object::load(&a.object)?, pose)?;
    let bodies = scene.bodies();
    let mut items = render::world_items(&bodies);
    let placed = robot.body_poses(&q, &hand);
    for (body, pose) in robot.bodies().iter().zip(&placed) {
        let role = match body.surface {
            Surface::Sensed(_) => ItemKind::SensedPad,
            Surface::Unsensed => ItemKind::RobotLink,
        };
        items.push(Item::shape(*pose, body.shape.as_ref(), role));
    }
    let tool = robot.tool_pose(&q).translation.vector;
    let bounds = a.close_up.then(|| {
        let o = scene.object_isometry().translation.vector;
        let lo = tool.inf(&o) - nalgebra::Vector3::new(0.2, 0.2, 0.05);
        let hi = tool.sup(&o) + nalgebra::Vector3::new(0.2, 0.2, 0.3);
        (Point3::from(lo), Point3::from(hi))
    });
    let options = RenderOptions {
        title: format!(
            "WAM + BH8 and the {} at ({:.2}, {:.2}, {:.2} rad); tool at ({:.3}, {:.3}, {:.3})",
            scene.object().name(),
            pose.x,
            pose.y,
            pose.theta,
            tool.x,
            tool.y,
            tool.z
        ),
        bounds,
        ..RenderOptions::default()
    };
    render::scene_png(&a.out, &items, &options)?;
    println!("wrote {}", a.out.display());
    Ok(())
}

fn omega(a: &OmegaArgs) -> Result<()> {
    if !(a.offset.is_finite() && a.offset > 0.0 && a.offset <= 0.2) {
        bail!("--offset: {} is not in (0, 0.2] metres", a.offset);
    }
    let (library, origin) = crate::shipped::wrt_library(None, &a.object)?;
    let Some(w) = library.get(&a.wrt) else {
        let names: Vec<&str> = library.wrts.iter().map(|w| w.name.as_str()).collect();
        bail!(
            "{}: no WRT named {:?} (it has {})",
            origin,
            a.wrt,
            names.join(", ")
        );
    };
    let scene = wrt::world::Scene::shipped(&a.object)?;
    let nominal = scene.pose();
    let poses: Vec<Pose2> = [-a.offset, 0.0, a.offset]
        .iter()
        .map(|d| Pose2::new(nominal.x + d, nominal.y, nominal.theta))
        .collect();
    render::omega::omega_png(&a.out, &wrt::sim::Simulator::wam_bh8(), &scene, w, &poses)?;
    println!("wrote {}", a.out.display());
    Ok(())
}
