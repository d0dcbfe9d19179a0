//! The analysis job: sweep the input range of a problem file, evaluate the requested instant
//! centres at every input and summarise what happened.

use crate::icr::{Icr, IcrSolver};
use crate::model::Mechanism;
use crate::sweep::{Sweep, Sweeper};

/// Result of [`analyze`].
#[derive(Debug, Clone)]
pub struct Analysis {
    pub sweep: Sweep,
    /// `centres[k][r]`: requested centre r at input k (Undefined where not assembled).
    pub centres: Vec<Vec<Icr>>,
    /// Length scale used for the tolerances.
    pub length: f64,
}

/// Sweeps `phis` (radians) on the branch of the initial configuration and evaluates the
/// mechanism's requested centres.
pub fn analyze(mech: &Mechanism, phis: &[f64]) -> Analysis {
    let mut sweeper = Sweeper::new(mech);
    let mut sweep = Sweep::default();
    sweeper.run(phis, &mut sweep);
    for k in 0..sweep.len() {
        if sweep.assembled[k] {
            let x = sweep.pose(k).to_vec();
            sweep.residual[k] =
                sweeper
                    .solver
                    .residual_value(&sweeper.cs, &x, &sweeper.x0, sweep.phi[k]);
        }
    }
    let length = sweeper.solver.length;
    let mut icr = IcrSolver::for_pairs(mech, &mech.icr_requests);
    let mut centres = Vec::with_capacity(sweep.len());
    for k in 0..sweep.len() {
        if !sweep.assembled[k] {
            centres.push(vec![Icr::Undefined; mech.icr_requests.len()]);
            continue;
        }
        let x = sweep.pose(k);
        icr.kennedy(x, length);
        let xdot = sweep.has_velocity[k].then(|| sweep.velocity(k));
        centres.push(
            mech.icr_requests
                .iter()
                .map(|&(i, j)| icr.centre(i, j, x, xdot, length))
                .collect(),
        );
    }
    Analysis {
        sweep,
        centres,
        length,
    }
}

/// A contiguous run of assembled inputs, in degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    pub from_deg: f64,
    pub to_deg: f64,
}

/// What a sweep found, for the command-line summary.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    pub inputs: usize,
    pub assembled: usize,
    /// Assembled runs of inputs, in increasing input order.
    pub assembled_ranges: Vec<Range>,
    /// Largest residual 1/2 |Phi|^2 and the input (degrees) where it occurs.
    pub largest_residual: (f64, f64),
    /// Per requested centre: inputs (degrees) where it is at infinity, and where undefined
    /// although assembled.
    pub at_infinity: Vec<Vec<f64>>,
    pub undefined: Vec<Vec<f64>>,
}

impl Analysis {
    /// Summarises the sweep.
    pub fn summary(&self) -> Summary {
        let s = &self.sweep;
        let mut order: Vec<usize> = (0..s.len()).collect();
        order.sort_by(|&a, &b| s.phi[a].total_cmp(&s.phi[b]));
        let mut ranges: Vec<Range> = Vec::new();
        let mut open = false;
        for &k in &order {
            let d = s.phi[k].to_degrees();
            if s.assembled[k] {
                match (open, ranges.last_mut()) {
                    (true, Some(r)) => r.to_deg = d,
                    _ => ranges.push(Range {
                        from_deg: d,
                        to_deg: d,
                    }),
                }
                open = true;
            } else {
                open = false;
            }
        }
        let mut largest = (0.0, 0.0);
        for k in 0..s.len() {
            if s.residual[k] > largest.0 || k == 0 {
                largest = (s.residual[k], s.phi[k].to_degrees());
            }
        }
        let n_req = self.centres.first().map_or(0, Vec::len);
        let mut at_infinity = vec![Vec::new(); n_req];
        let mut undefined = vec![Vec::new(); n_req];
        for &k in &order {
            if !s.assembled[k] {
                continue;
            }
            for (r, c) in self.centres[k].iter().enumerate() {
                match c {
                    Icr::AtInfinity { .. } => at_infinity[r].push(s.phi[k].to_degrees()),
                    Icr::Undefined => undefined[r].push(s.phi[k].to_degrees()),
                    Icr::Finite(_) => {}
                }
            }
        }
        Summary {
            inputs: s.len(),
            assembled: s.assembled.iter().filter(|&&a| a).count(),
            assembled_ranges: ranges,
            largest_residual: largest,
            at_infinity,
            undefined,
        }
    }
}
