use wrt::model::arm::*;
use wrt::world::{Object, Pose2, Scene, Table};
fn main() {
    let sim = wrt::sim::Simulator::wam_bh8();
    let lib = wrt::wrt::WrtLibrary::load("config/wrts/pitcher.toml".as_ref()).unwrap();
    let w = &lib.wrts[0];
    let table = Table::new(-0.35, [0.6, 0.0], [0.8, 1.2], 0.04).unwrap();
    let scene = Scene::new(table, Object::load("pitcher").unwrap(), Pose2::new(0.55, 0.0, 0.0)).unwrap();
    let e = Pose2::new(0.55, 0.0, 0.0);
    let spec = ObservationSpec { position_quantum: 0.001, angle_quantum: 0.01 };
    for (dx, dy, dt) in [(0.0, 0.0, 0.0), (0.01, 0.0, 0.0), (0.0, 0.01, 0.0), (0.0, 0.0, 0.1), (-0.03, 0.0, 0.0), (0.03, 0.02, 0.0)] {
        let wp = Pose2::new(0.55 + dx, dy, dt);
        let t0 = std::time::Instant::now();
        let exec = sim.execute(&trajectory(w, &e, -0.35).unwrap(), &environment(&scene, &wp).unwrap()).unwrap();
        let dt_ = t0.elapsed();
        let tool = sim.robot().tool_pose(&exec.joints);
        let o = spec.observe(&exec, &tool, &e.to_isometry(-0.35));
        let elems: Vec<String> = exec.closing.iter().flat_map(|c| c.readings.iter().map(|r| r.element.clone())).collect();
        println!("{:?} {:?} -> {:?} touched {:010b} {:?} closing {:?} [{:?}]", (dx,dy,dt), match &exec.outcome { wrt::sim::Outcome::Contact(r) => format!("contact {:?}", r.iter().map(|r| r.element.clone()).collect::<Vec<_>>()), o => format!("{o:?}") }, outcome(&exec, w, &wp.to_isometry(-0.35)), o.touched(), o.values(), elems, dt_);
    }
}
