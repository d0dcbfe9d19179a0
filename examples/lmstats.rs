//! Statistics of the position solves in sweeps of random designs of a synthesis problem.
use centrode::problem::Problem;
use centrode::sweep::{Sweep, Sweeper};
use centrode::synthesis::SynthesisProblem;
fn main() {
    let name = std::env::args()
        .nth(1)
        .unwrap_or("problems/path_case3.toml".into());
    let p = Problem::load(std::path::Path::new(&name)).unwrap();
    let sp = SynthesisProblem::from_problem(&p).unwrap();
    let (lo, hi) = sp.bounds();
    let mut s: u64 = 12345;
    let mut sw = Sweeper::new(&sp.mech);
    let mut out = Sweep::default();
    let phis: Vec<f64> = (0..18).map(|k| (k as f64 * 20.0).to_radians()).collect();
    let t = std::time::Instant::now();
    let n = 500;
    let mut assembled = 0;
    for _ in 0..n {
        let z: Vec<f64> = (0..sp.n())
            .map(|i| {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                lo[i] + (hi[i] - lo[i]) * ((s >> 11) as f64 / (1u64 << 53) as f64)
            })
            .collect();
        let mut x0 = vec![0.0; sp.mech.n_x()];
        sp.initial_coordinates(&z, &mut x0);
        sw.set_design(&x0);
        sw.run(&phis, &mut out);
        assembled += out.assembled.iter().filter(|&&a| a).count();
    }
    println!("{:.1} us per sweep; assembled {:.1}%; LM calls per sweep {:.1}, iterations per call {:.1}, exhausted {}",
        t.elapsed().as_secs_f64() * 1e6 / n as f64, 100.0 * assembled as f64 / (18 * n) as f64,
        sw.solver.lm_calls as f64 / n as f64, sw.solver.lm_iterations as f64 / sw.solver.lm_calls.max(1) as f64, sw.solver.lm_exhausted);
}
