use centrode::problem::Problem;
use centrode::synthesis::{Evaluator, SynthesisProblem};
fn main() {
    let name = std::env::args().nth(1).unwrap();
    let mu: f64 = std::env::args()
        .nth(2)
        .map(|s| s.parse().unwrap())
        .unwrap_or(1.0);
    let spread: f64 = std::env::args()
        .nth(3)
        .map(|s| s.parse().unwrap())
        .unwrap_or(0.004);
    let text = std::fs::read_to_string(&name)
        .unwrap()
        .replace("penalty_weight = 1.0", &format!("penalty_weight = {mu:?}"));
    let p = Problem::parse(std::path::Path::new(&name), &text).unwrap();
    let sp = SynthesisProblem::from_problem(&p).unwrap();
    let mut ev = Evaluator::new(&sp);
    let (lo, hi) = sp.bounds();
    let z0 = sp.initial_design();
    let mut s: u64 = 7;
    let n = sp.n();
    let mut g = vec![0.0; n];
    for _ in 0..3 {
        let z: Vec<f64> = (0..n)
            .map(|i| {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                let u = (s >> 11) as f64 / (1u64 << 53) as f64;
                (z0[i] + spread * (hi[i] - lo[i]) * (2.0 * u - 1.0)).clamp(lo[i], hi[i])
            })
            .collect();
        let f = ev.objective_and_gradient(&z, &mut g);
        let (_, rep) = ev.report(&z);
        let un: usize = rep.iter().flatten().filter(|r| !r.assembled).count();
        println!(
            "f {f:.6e} unassembled {un} converged {}",
            ev.closest_converged()
        );
        for i in 0..n {
            for h in [1e-5, 1e-6, 1e-7] {
                let (mut zp, mut zm) = (z.clone(), z.clone());
                zp[i] += h;
                zm[i] -= h;
                let fd = (ev.objective(&zp) - ev.objective(&zm)) / (2.0 * h);
                println!(
                    "  {:<16} h {h:e} an {:>14.8} fd {:>14.8} diff {:.2e}",
                    sp.variables[i].name,
                    g[i],
                    fd,
                    g[i] - fd
                );
            }
        }
    }
}
