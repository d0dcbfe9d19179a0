//! The multihomogeneous start system: where the unknowns fall into groups in which each
//! equation has low degree (bilinear systems, say), fewer paths than the total degree.
//!
//! With the unknowns partitioned into groups x^(1), ..., x^(m) of sizes n_1..n_m and d_ij the
//! degree of equation i in group j, the start system is the linear product
//!
//!   G_i(x) = prod_j prod_(k = 1..d_ij) (a_ijk . x^(j) + b_ijk),
//!
//! with random complex a, b. A start solution chooses for each equation one factor, such that
//! each group j is chosen by exactly n_j equations; its coordinates in group j solve the n_j
//! chosen linear factors. Their number is the multihomogeneous Bezout number
//! sum over those choices of prod_i d_(i j_i), at most the total degree and, for generic
//! coefficients of F's monomials, its number of isolated solutions. Paths follow
//! H = (1 - t) gamma G^ + t z_0^(e_i) F^ (e_i = sum_j d_ij - deg F_i, so both sides have the
//! same degree) in projective coordinates on a random chart, as the total-degree homotopy's.

use rand::{Rng, SeedableRng};
use rayon::prelude::*;

use super::certify::bombieri_weyl;
use super::linear::{lu_in_place, lu_solve};
use super::polynomial::PolynomialSystem;
use super::solve::{follow, summarize, Solutions, SolveError, SolveSettings};
use super::tracker::Homotopy;
use super::C64;

/// One linear factor a . x^(j) + b of a start equation.
#[derive(Debug, Clone)]
struct Factor {
    group: usize,
    a: Vec<C64>,
    b: C64,
}

/// The linear-product homotopy to a target system.
pub struct LinearProductHomotopy<'a> {
    system: &'a PolynomialSystem,
    groups: Vec<Vec<usize>>,
    /// Per equation, its factors (sum_j d_ij of them).
    factors: Vec<Vec<Factor>>,
    /// Per equation, the power of z_0 that lifts F_i^ to the factors' degree.
    lift: Vec<u32>,
    gamma: C64,
    chart: Vec<C64>,
}

/// The degree of each equation in each group: `d[i][j]`.
pub fn group_degrees(system: &PolynomialSystem, groups: &[Vec<usize>]) -> Vec<Vec<u32>> {
    system
        .polynomials()
        .iter()
        .map(|p| {
            groups
                .iter()
                .map(|g| {
                    p.terms()
                        .iter()
                        .map(|t| g.iter().map(|&v| t.exps[v]).sum::<u32>())
                        .max()
                        .unwrap_or(0)
                })
                .collect()
        })
        .collect()
}

/// Every choice of a group per equation that takes group j exactly n_j times (d_ij > 0).
fn assignments(d: &[Vec<u32>], sizes: &[usize]) -> Vec<Vec<usize>> {
    fn go(
        i: usize,
        d: &[Vec<u32>],
        left: &mut Vec<usize>,
        now: &mut Vec<usize>,
        out: &mut Vec<Vec<usize>>,
    ) {
        if i == d.len() {
            out.push(now.clone());
            return;
        }
        for j in 0..left.len() {
            if left[j] > 0 && d[i][j] > 0 {
                left[j] -= 1;
                now.push(j);
                go(i + 1, d, left, now, out);
                now.pop();
                left[j] += 1;
            }
        }
    }
    let mut out = Vec::new();
    go(0, d, &mut sizes.to_vec(), &mut Vec::new(), &mut out);
    out
}

/// The multihomogeneous Bezout number of `system` for the partition `groups`.
pub fn multihomogeneous_bezout(system: &PolynomialSystem, groups: &[Vec<usize>]) -> u64 {
    let d = group_degrees(system, groups);
    let sizes: Vec<usize> = groups.iter().map(Vec::len).collect();
    assignments(&d, &sizes)
        .iter()
        .map(|a| {
            a.iter()
                .enumerate()
                .map(|(i, &j)| u64::from(d[i][j]))
                .product::<u64>()
        })
        .sum()
}

impl<'a> LinearProductHomotopy<'a> {
    /// The homotopy to `system` for the partition `groups` (every unknown in exactly one),
    /// its factors, gamma and chart drawn from `seed`.
    pub fn new(
        system: &'a PolynomialSystem,
        groups: &[Vec<usize>],
        seed: u64,
    ) -> Result<Self, SolveError> {
        let n = system.n();
        let mut seen = vec![0usize; n];
        for g in groups {
            for &v in g {
                if v >= n {
                    return Err(SolveError::Shape(format!(
                        "unknown {v} of a group is not one of the {n}"
                    )));
                }
                seen[v] += 1;
            }
        }
        if let Some(v) = seen.iter().position(|&c| c != 1) {
            return Err(SolveError::Shape(format!(
                "unknown {v} is in {} groups (each must be in one)",
                seen[v]
            )));
        }
        let d = group_degrees(system, groups);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mut c = || C64::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
        let factors: Vec<Vec<Factor>> = d
            .iter()
            .map(|di| {
                di.iter()
                    .enumerate()
                    .flat_map(|(j, &dij)| (0..dij).map(move |_| j))
                    .collect::<Vec<usize>>()
            })
            .collect::<Vec<_>>()
            .into_iter()
            .map(|gs| {
                gs.into_iter()
                    .map(|j| Factor {
                        group: j,
                        a: (0..groups[j].len()).map(|_| c()).collect(),
                        b: c(),
                    })
                    .collect()
            })
            .collect();
        let degrees = system.degrees();
        let lift = factors
            .iter()
            .zip(&degrees)
            .map(|(f, &deg)| (f.len() as u32).saturating_sub(deg))
            .collect();
        let chart = (0..=n).map(|_| c()).collect();
        let angle: f64 = rng.random_range(0.0..std::f64::consts::TAU);
        Ok(LinearProductHomotopy {
            system,
            groups: groups.to_vec(),
            factors,
            lift,
            gamma: C64::new(angle.cos(), angle.sin()),
            chart,
        })
    }

    /// The start solutions (affine), one per choice of factors.
    pub fn starts(&self) -> Vec<Vec<C64>> {
        let n = self.system.n();
        let d = group_degrees(self.system, &self.groups);
        let sizes: Vec<usize> = self.groups.iter().map(Vec::len).collect();
        let mut out = Vec::new();
        for assign in assignments(&d, &sizes) {
            // Each equation's choice among its factors of the assigned group.
            let options: Vec<Vec<usize>> = assign
                .iter()
                .enumerate()
                .map(|(i, &j)| {
                    (0..self.factors[i].len())
                        .filter(|&k| self.factors[i][k].group == j)
                        .collect()
                })
                .collect();
            let mut pick = vec![0usize; n];
            loop {
                let mut x = vec![C64::new(0.0, 0.0); n];
                let mut ok = true;
                for (j, g) in self.groups.iter().enumerate() {
                    let rows: Vec<&Factor> = (0..n)
                        .filter(|&i| assign[i] == j)
                        .map(|i| &self.factors[i][options[i][pick[i]]])
                        .collect();
                    let m = g.len();
                    let mut a: Vec<C64> = rows.iter().flat_map(|f| f.a.iter().copied()).collect();
                    let mut b: Vec<C64> = rows.iter().map(|f| -f.b).collect();
                    let (mut perm, mut scratch) = (vec![0; m], vec![C64::new(0.0, 0.0); m]);
                    if !lu_in_place(&mut a, m, &mut perm) {
                        ok = false;
                        break;
                    }
                    lu_solve(&a, m, &perm, &mut b, &mut scratch);
                    for (k, &v) in g.iter().enumerate() {
                        x[v] = b[k];
                    }
                }
                if ok {
                    out.push(x);
                }
                // The next combination of picks (mixed radix).
                let mut i = 0;
                while i < n {
                    pick[i] += 1;
                    if pick[i] < options[i].len() {
                        break;
                    }
                    pick[i] = 0;
                    i += 1;
                }
                if i == n {
                    break;
                }
            }
        }
        out
    }

    /// Affine `x` as a point of the chart: (1, x) / (a . (1, x)).
    pub fn on_chart(&self, x: &[C64]) -> Vec<C64> {
        super::tracker::affine_on_chart(&self.chart, x)
    }
}

impl Homotopy for LinearProductHomotopy<'_> {
    fn size(&self) -> usize {
        self.system.n() + 1
    }

    fn workspace(&self) -> usize {
        let n = self.system.n();
        let most = self.factors.iter().map(Vec::len).max().unwrap_or(0);
        n + n * (n + 1) + 3 * most + 2 + self.system.workspace()
    }

    fn evaluate(
        &self,
        z: &[C64],
        t: C64,
        rhs: &mut [C64],
        jac: &mut [C64],
        ws: &mut [C64],
        dt: bool,
    ) {
        let n = self.system.n();
        let m = n + 1;
        let most = self.factors.iter().map(Vec::len).max().unwrap_or(0);
        let (f, rest) = ws.split_at_mut(n);
        let (jf, rest) = rest.split_at_mut(n * m);
        let (vals, rest) = rest.split_at_mut(most);
        let (pre, rest) = rest.split_at_mut(most + 1);
        let (suf, sys) = rest.split_at_mut(most + 1);
        self.system.evaluate_homogeneous(z, f, jf, sys);
        let g = self.gamma * (1.0 - t);
        let one = C64::new(1.0, 0.0);
        for i in 0..n {
            // The target's row lifted by z_0^e.
            let e = self.lift[i];
            let (z0e, z0e1) = if e == 0 {
                (one, C64::new(0.0, 0.0))
            } else {
                (z[0].powu(e), z[0].powu(e - 1) * f64::from(e))
            };
            let fi = f[i] * z0e;
            for j in 0..m {
                jac[i * m + j] = jf[i * m + j] * z0e * t;
            }
            jac[i * m] += f[i] * z0e1 * t;
            // The start row: the product of its factors a . z^(j) + b z_0, with its derivative
            // from prefix and suffix products.
            let fs = &self.factors[i];
            let q = fs.len();
            for (k, fac) in fs.iter().enumerate() {
                let grp = &self.groups[fac.group];
                vals[k] = fac.b * z[0]
                    + grp
                        .iter()
                        .zip(&fac.a)
                        .map(|(&v, a)| a * z[v + 1])
                        .sum::<C64>();
            }
            pre[0] = one;
            for k in 0..q {
                pre[k + 1] = pre[k] * vals[k];
            }
            suf[q] = one;
            for k in (0..q).rev() {
                suf[k] = suf[k + 1] * vals[k];
            }
            let gi = pre[q];
            for (k, fac) in fs.iter().enumerate() {
                let others = pre[k] * suf[k + 1] * g;
                jac[i * m] += others * fac.b;
                for (&v, a) in self.groups[fac.group].iter().zip(&fac.a) {
                    jac[i * m + v + 1] += others * a;
                }
            }
            rhs[i] = if dt {
                fi - self.gamma * gi
            } else {
                g * gi + fi * t
            };
        }
        super::tracker::chart_row(&self.chart, z, n, rhs, jac, dt);
    }
}

/// Every isolated solution of `system` by the linear-product homotopy of the partition
/// `groups` of its unknowns: the multihomogeneous Bezout number of paths, in parallel,
/// classified as [`super::solve()`]'s.
pub fn solve_multihomogeneous(
    system: &PolynomialSystem,
    groups: &[Vec<usize>],
    settings: &SolveSettings,
) -> Result<Solutions, SolveError> {
    let bezout = multihomogeneous_bezout(system, groups);
    if bezout > settings.max_paths {
        return Err(SolveError::TooManyPaths {
            bezout,
            limit: settings.max_paths,
        });
    }
    let h = LinearProductHomotopy::new(system, groups, settings.seed)?;
    let starts = h.starts();
    let norm = bombieri_weyl(system);
    let paths = starts
        .par_iter()
        .enumerate()
        .map(|(k, x)| follow(&h, system, norm, k as u64, h.on_chart(x), settings))
        .collect();
    Ok(summarize(paths, starts.len() as u64, settings))
}
