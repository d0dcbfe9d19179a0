use centrode::problem::Problem;
use centrode::sweep::{Sweep, Sweeper};
use centrode::synthesis::SynthesisProblem;
fn main() {
    let p = Problem::load(std::path::Path::new("problems/path_case3.toml")).unwrap();
    let sp = SynthesisProblem::from_problem(&p).unwrap();
    let (lo, hi) = sp.bounds();
    let mut s: u64 = 12345;
    let mut sw = Sweeper::new(&sp.mech);
    let mut out = Sweep::default();
    let phis: Vec<f64> = (0..18).map(|k| (k as f64 * 20.0).to_radians()).collect();
    for _ in 0..20 {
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
        let before = sw.solver.lm_exhausted;
        sw.run(&phis, &mut out);
        if sw.solver.lm_exhausted > before {
            std::env::set_var("LMDEBUG", "1");
            sw.run(&phis, &mut out);
            return;
        }
    }
}
