//! Renders the table and an object to a PNG (the `wrt render scene` command adds the robot).
//!
//! `cargo run --example render_world -- [object] [out.png] [x y theta]`, e.g.
//! `cargo run --example render_world -- pitcher pitcher.png 0.55 0.0 0.4`.

#![warn(missing_docs)]

use nalgebra::Point3;
use wrt::render::{self, RenderOptions};
use wrt::world::{Object, Pose2, Scene, Table};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let object = args.first().map_or("pitcher", String::as_str);
    let out = args.get(1).map_or("scene.png", String::as_str);
    let num = |i: usize, d: f64| args.get(i).map_or(Ok(d), |s| s.parse::<f64>());
    let pose = Pose2::new(num(2, 0.55)?, num(3, 0.0)?, num(4, 0.4)?);
    let table = Table::new(-0.35, [0.6, 0.0], [0.8, 1.2], 0.04)?;
    let scene = Scene::new(table, Object::load(object)?, pose)?;
    let bodies = scene.bodies();
    let items = render::world_items(&bodies);
    let (x, y, z) = (pose.x, pose.y, scene.table().height());
    let options = RenderOptions {
        title: format!(
            "{object} at ({:.2}, {:.2}, {:.2} rad) on the table",
            pose.x, pose.y, pose.theta
        ),
        bounds: Some((
            Point3::new(x - 0.25, y - 0.25, z - 0.06),
            Point3::new(x + 0.25, y + 0.25, z + 0.32),
        )),
        ..RenderOptions::default()
    };
    render::scene_png(out.as_ref(), &items, &options)?;
    println!("wrote {out}");
    Ok(())
}
