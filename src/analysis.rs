//! Analysis: sweep a mechanism over the requested inputs, evaluate the requested instant
//! centres at every input and summarise what happened.

use crate::kinematics::icr::{Icr, IcrSolver};
use crate::kinematics::mechanism::Mechanism;
use crate::kinematics::sweep::{Sweep, Sweeper};

/// What to analyse: the inputs to sweep and the centres to report. Kept apart from the
/// mechanism, so one mechanism serves many requests.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AnalysisRequest {
    /// Free text shown in reports.
    pub title: String,
    /// Input values phi, radians (0 is the initial configuration).
    pub phi: Vec<f64>,
    /// Centres `(body, relative_to)` by body index.
    pub centres: Vec<(usize, usize)>,
}

impl AnalysisRequest {
    /// Inputs from `from` to `to` degrees in steps of `step` degrees (both ends included when
    /// the span is a whole number of steps), with no centres.
    pub fn degrees(from: f64, to: f64, step: f64) -> AnalysisRequest {
        let n = range_steps(from, to, step).max(0.0) as usize;
        AnalysisRequest {
            title: String::new(),
            phi: (0..=n)
                .map(|k| (from + k as f64 * step).to_radians())
                .collect(),
            centres: Vec::new(),
        }
    }

    /// Adds the centre of `body` relative to `relative_to` (body indices).
    pub fn with_centre(mut self, body: usize, relative_to: usize) -> AnalysisRequest {
        self.centres.push((body, relative_to));
        self
    }
}

/// Steps of `step` from `from` that stay within `to` (a rounding of 1e-9 of a step allowed),
/// so that the range from, from + step, ... holds `to` when it is a whole number of steps away.
pub fn range_steps(from: f64, to: f64, step: f64) -> f64 {
    ((to - from) / step + 1e-9).floor()
}

/// An input in degrees as the user wrote it: radians converted back, rounded to 1e-9 degree
/// (the inputs are given in degrees; the round trip through radians leaves noise in the last
/// digit, 59.99999999999999 for 60).
pub fn input_degrees(phi: f64) -> f64 {
    let d = phi.to_degrees();
    let r = (d * 1e9).round() / 1e9;
    if r.is_finite() && (r - d).abs() <= 1e-12 * d.abs().max(1.0) {
        r
    } else {
        d
    }
}

/// Result of [`analyze`].
#[derive(Debug, Clone)]
pub struct Analysis {
    /// Poses, velocities per unit input and residuals at every input.
    pub sweep: Sweep,
    /// The centres evaluated, `(body, relative_to)`, in the order of `centres[k]`.
    pub pairs: Vec<(usize, usize)>,
    /// `centres[k][r]`: requested centre r at input k (Undefined where not assembled).
    pub centres: Vec<Vec<Icr>>,
    /// Length scale used for the tolerances.
    pub length: f64,
}

/// Sweeps the request's inputs on the branch of the initial configuration and evaluates the
/// requested centres.
pub fn analyze(mech: &Mechanism, request: &AnalysisRequest) -> Analysis {
    let pairs = &request.centres;
    let mut sweeper = Sweeper::new(mech);
    let mut sweep = Sweep::default();
    sweeper.run(&request.phi, &mut sweep);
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
    let mut icr = IcrSolver::for_pairs(mech, pairs);
    let mut centres = Vec::with_capacity(sweep.len());
    for k in 0..sweep.len() {
        if !sweep.assembled[k] {
            centres.push(vec![Icr::Undefined; pairs.len()]);
            continue;
        }
        let x = sweep.pose(k);
        icr.kennedy(x, length);
        let xdot = sweep.has_velocity[k].then(|| sweep.velocity(k));
        centres.push(
            pairs
                .iter()
                .map(|&(i, j)| icr.centre(i, j, x, xdot, length))
                .collect(),
        );
    }
    Analysis {
        sweep,
        pairs: pairs.clone(),
        centres,
        length,
    }
}

/// A contiguous run of assembled inputs, in degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// First input of the run, degrees.
    pub from_deg: f64,
    /// Last input of the run, degrees.
    pub to_deg: f64,
}

/// What a sweep found, for the command-line summary.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Inputs swept.
    pub inputs: usize,
    /// Inputs where the mechanism assembles.
    pub assembled: usize,
    /// Assembled runs of inputs, in increasing input order.
    pub assembled_ranges: Vec<Range>,
    /// Largest residual 1/2 |Phi|^2 and the input (degrees) where it occurs.
    pub largest_residual: (f64, f64),
    /// Per requested centre: inputs (degrees) where it is at infinity.
    pub at_infinity: Vec<Vec<f64>>,
    /// Per requested centre: inputs (degrees) where it is undefined although assembled.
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
            let d = input_degrees(s.phi[k]);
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
                largest = (s.residual[k], input_degrees(s.phi[k]));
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
                    Icr::AtInfinity { .. } => at_infinity[r].push(input_degrees(s.phi[k])),
                    Icr::Undefined => undefined[r].push(input_degrees(s.phi[k])),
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

/// A sweep with Kennedy centres of chosen pairs at every input, on buffers reused from call to
/// call (no allocation after the first sweep): the unit of work of the sweep benchmarks and of
/// repeated analyses of one mechanism.
pub struct CentreSweep {
    sweeper: Sweeper,
    icr: IcrSolver,
    pairs: Vec<(usize, usize)>,
    phis: Vec<f64>,
    /// Poses of the last sweep.
    pub sweep: Sweep,
    /// Homogeneous centres of the last sweep (units of the length scale), per input the pairs
    /// in order; None where not found.
    pub centres: Vec<Option<crate::numeric::planar::Vec3>>,
}

impl CentreSweep {
    /// Sweeps of `mech` over `phis` (radians) with the centres of `pairs`.
    pub fn new(mech: &Mechanism, pairs: &[(usize, usize)], phis: &[f64]) -> CentreSweep {
        CentreSweep {
            sweeper: Sweeper::new(mech),
            icr: IcrSolver::for_pairs(mech, pairs),
            pairs: pairs.to_vec(),
            phis: phis.to_vec(),
            sweep: Sweep::default(),
            centres: Vec::new(),
        }
    }

    /// The sweep's settings (for example to compare the batch closed form with step-by-step
    /// solves).
    pub fn settings_mut(&mut self) -> &mut crate::kinematics::sweep::SweepSettings {
        &mut self.sweeper.settings
    }

    /// One sweep with its centres; returns a checksum of the centres (sum of their x and y).
    pub fn run(&mut self) -> f64 {
        self.sweeper.run(&self.phis, &mut self.sweep);
        let length = self.sweeper.solver.length;
        self.centres
            .resize(self.sweep.len() * self.pairs.len(), None);
        self.icr
            .kennedy_poses(&self.sweep.x, length, &self.pairs, &mut self.centres);
        self.centres.iter().flatten().map(|h| h.x + h.y).sum()
    }
}
