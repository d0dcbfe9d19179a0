use centrode::icr::IcrSolver;
use centrode::problem::Problem;
use centrode::sweep::{Sweep, Sweeper};
use centrode::Mechanism;
fn main() {
    let which: Vec<String> = std::env::args().skip(1).collect();
    for name in which.iter().map(String::as_str) {
        let m =
            Mechanism::from_problem(&Problem::load(std::path::Path::new(name)).unwrap()).unwrap();
        let phis: Vec<f64> = (0..360).map(|k| (k as f64 - 180.0).to_radians()).collect();
        let mut sw = Sweeper::new(&m);
        let mut out = Sweep::default();
        let mut icr = IcrSolver::new(&m);
        let reps = 2000;
        let t = std::time::Instant::now();
        let mut acc = 0.0;
        for _ in 0..reps {
            sw.run(&phis, &mut out);
            for k in 0..out.len() {
                icr.kennedy(out.pose(k), sw.solver.length);
                for &(i, j) in &m.icr_requests {
                    acc += icr.kennedy_homogeneous(i, j).unwrap().x;
                }
            }
        }
        let dt = t.elapsed().as_secs_f64() / (reps * 360) as f64;
        println!(
            "{name}: {:.0} ns per input step; steps {} rejected {} ({acc:.1})",
            dt * 1e9,
            sw.steps,
            sw.rejected
        );
    }
}
