use wrt::robot::Robot;
use wrt::world::{Object, Scene};
use wrt::wrt::generate::*;
fn main() {
    let scene = Scene::load("config/scene.toml".as_ref()).unwrap();
    let robot = Robot::wam_bh8();
    let g = HandGeometry::new(&robot).unwrap();
    for p in [0.0, 0.5, 0.785, 1.0, 1.2, 1.25, 1.4, 1.5708] {
        println!("p {p:.3} sep {:.4} depth {:.4}", g.separation(p), g.depth(p));
    }
    let obj = Object::load("box").unwrap();
    for (i, f) in obj.faces().iter().enumerate() { println!("face {i} n {:?} off {:.3}", f.normal.into_inner().as_slice(), f.offset); }
    let pairs = face_pairs(&obj, 0.13, 0.1).unwrap();
    for p in &pairs { println!("pair {} {} sep {:.4} area {:.4}", p.first, p.second, p.separation, p.overlap_area);
      for pt in grasp_points(p, 0.04, 0.01).unwrap() { println!("  {:?} {:.3?} sep {:.3}", pt.cell, pt.centre.coords.as_slice(), pt.separation); } }
    let mut cfg = GenerateConfig::default();
    if let Some(s) = std::env::args().nth(1) { cfg.spacing = s.parse().unwrap(); }
    let t = std::time::Instant::now();
    let out = generate(&obj, &robot, scene.table(), &cfg).unwrap();
    println!("took {:?}", t.elapsed());
    println!("{:?}", out.report);
    for c in &out.candidates { println!("{} rob {:.3} planned {} via {} centre {:.3?}", c.wrt.name, c.robustness, c.planned, c.wrt.via.len(), c.point.centre.coords.as_slice()); }
}
