//! Start designs spread over the bounds: Latin hypercube sampling.

use rand::seq::SliceRandom;
use rand::Rng;

/// `n` points in the box [lo, hi]: each coordinate's range is cut into n strata, each stratum
/// used once, with a random point inside it.
pub fn latin_hypercube(n: usize, lo: &[f64], hi: &[f64], rng: &mut impl Rng) -> Vec<Vec<f64>> {
    let d = lo.len();
    let mut pts = vec![vec![0.0; d]; n];
    let mut perm: Vec<usize> = (0..n).collect();
    for j in 0..d {
        perm.shuffle(rng);
        for (i, p) in pts.iter_mut().enumerate() {
            let u = (perm[i] as f64 + rng.random::<f64>()) / n as f64;
            p[j] = lo[j] + u * (hi[j] - lo[j]);
        }
    }
    pts
}
