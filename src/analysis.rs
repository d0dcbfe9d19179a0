//! Analysis: sweep a mechanism over the requested inputs, evaluate the requested instant
//! centres at every input and summarise what happened.

use crate::kinematics::icr::{Icr, IcrSolver};
use crate::kinematics::mechanism::Mechanism;
use crate::kinematics::motion::{
    angular_acceleration, angular_rate, base_direction, rotation, transmission_angle,
};
use crate::kinematics::sweep::{Sweep, Sweeper};
use crate::numeric::planar::{point, rotate};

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
    /// Per centre, the body in whose frame (as it stood at the initial pose) the centre is
    /// expressed; None: the ground's (the fixed centrode when `relative_to` is the ground; the
    /// body itself gives the moving centrode). Empty means None for every centre.
    pub frames: Vec<Option<usize>>,
    /// Whether to compute accelerations per unit input (d^2 x / d phi^2).
    pub accelerations: bool,
    /// The input's speed (rad/s) and acceleration (rad/s^2) that turn the derivatives per
    /// unit input into time derivatives; None: per unit input.
    pub input_speed: Option<InputSpeed>,
}

/// A constant input speed or a speeding-up input at one instant: phi' = `speed` rad/s and
/// phi'' = `acceleration` rad/s^2, so that v = x_phi phi' and a = x_phiphi phi'^2 + x_phi phi''.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InputSpeed {
    /// rad/s.
    pub speed: f64,
    /// rad/s^2.
    pub acceleration: f64,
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
            ..AnalysisRequest::default()
        }
    }

    /// Adds the centre of `body` relative to `relative_to` (body indices), in the ground's
    /// frame.
    pub fn with_centre(self, body: usize, relative_to: usize) -> AnalysisRequest {
        self.with_centre_in(body, relative_to, None)
    }

    /// Adds the centre of `body` relative to `relative_to` expressed in the frame of body
    /// `frame` as it stood at the initial pose (None: the ground's).
    pub fn with_centre_in(
        mut self,
        body: usize,
        relative_to: usize,
        frame: Option<usize>,
    ) -> AnalysisRequest {
        self.frames.resize(self.centres.len(), None);
        self.centres.push((body, relative_to));
        self.frames.push(frame);
        self
    }

    /// Adds accelerations per unit input.
    pub fn with_accelerations(mut self) -> AnalysisRequest {
        self.accelerations = true;
        self
    }

    /// The frame of centre r (None: the ground's).
    pub fn frame(&self, r: usize) -> Option<usize> {
        self.frames.get(r).copied().flatten()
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
    as_given(phi.to_degrees())
}

/// A value the user gave, back from a round trip through another unit: rounded to 1e-9
/// where that changes it by no more than rounding (14.999999999999998 -> 15), -0 as 0.
pub fn as_given(v: f64) -> f64 {
    let r = (v * 1e9).round() / 1e9;
    let v = if r.is_finite() && (r - v).abs() <= 1e-12 * v.abs().max(1.0) {
        r
    } else {
        v
    };
    if v == 0.0 {
        0.0
    } else {
        v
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
    /// Per centre, the frame it is expressed in (None: the ground's).
    pub frames: Vec<Option<usize>>,
    /// Accelerations per unit input, `n_x` per input (empty unless requested; zero where not
    /// available).
    pub xddot: Vec<f64>,
    /// Whether entry k of `xddot` holds an acceleration (requested, assembled, Phi_q regular).
    pub has_acceleration: Vec<bool>,
    /// Length scale used for the tolerances.
    pub length: f64,
}

/// A body's rotation from its initial pose and its rates, per input of an analysis.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyMotion {
    /// The body (index).
    pub body: usize,
    /// Rotation from the initial pose, radians, continued along the inputs from phi = 0 (so a
    /// crank that turns once reaches 2 pi).
    pub angle: Vec<f64>,
    /// Angular velocity per unit input, d theta / d phi (None where there is no velocity).
    pub omega: Vec<Option<f64>>,
    /// Angular acceleration per unit input, d^2 theta / d phi^2 (None where there is none).
    pub alpha: Vec<Option<f64>>,
}

/// The transmission angle at a joint of two moving binary links, per input.
#[derive(Debug, Clone, PartialEq)]
pub struct Transmission {
    /// The joint (point index) and the other points of its two links.
    pub joint: (usize, usize, usize),
    /// Radians in [0, pi], per input (None where not assembled).
    pub angle: Vec<Option<f64>>,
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
            let x = &sweep.x[k * sweep.n_x..(k + 1) * sweep.n_x];
            sweep.residual[k] = sweeper.residual_value(x, sweep.phi[k]);
        }
    }
    let length = sweeper.solver.length;
    let n_x = sweep.n_x;
    let (mut xddot, mut has_acceleration) = (Vec::new(), Vec::new());
    if request.accelerations {
        xddot.resize(sweep.len() * n_x, 0.0);
        has_acceleration.resize(sweep.len(), false);
        for k in 0..sweep.len() {
            if sweep.has_velocity[k] {
                let row = k * n_x..(k + 1) * n_x;
                has_acceleration[k] = sweeper
                    .acceleration(
                        sweep.pose(k),
                        sweep.phi[k],
                        sweep.velocity(k),
                        &mut xddot[row],
                    )
                    .is_ok();
            }
        }
    }
    let frames: Vec<Option<usize>> = (0..pairs.len()).map(|r| request.frame(r)).collect();
    let x0 = mech.initial_coordinates();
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
                .zip(&frames)
                .map(|(&(i, j), &f)| {
                    let c = icr.centre(i, j, x, xdot, length);
                    match f {
                        Some(f) => in_frame(mech, f, &x0, x, c),
                        None => c,
                    }
                })
                .collect(),
        );
    }
    Analysis {
        sweep,
        pairs: pairs.clone(),
        centres,
        frames,
        xddot,
        has_acceleration,
        length,
    }
}

/// A centre found in the ground's coordinates at pose `x`, expressed in the coordinates of
/// body `frame` as it stood at the initial pose `x0`: with b0 the frame's first base point and
/// theta its rotation from the initial pose, p_F = x0_b0 + R(-theta) (p - x_b0); a direction at
/// infinity turns by -theta.
pub fn in_frame(mech: &Mechanism, frame: usize, x0: &[f64], x: &[f64], c: Icr) -> Icr {
    let (b0, _) = mech.base_pair(frame);
    let theta = rotation(
        base_direction(mech, frame, x0),
        base_direction(mech, frame, x),
    );
    match c {
        Icr::Finite(p) => Icr::Finite(point(x0, b0) + rotate(-theta, p - point(x, b0))),
        Icr::AtInfinity { direction } => Icr::AtInfinity {
            direction: rotate(-theta, direction),
        },
        Icr::Undefined => Icr::Undefined,
    }
}

impl Analysis {
    /// The acceleration per unit input of entry k (None unless requested and available).
    pub fn acceleration(&self, k: usize) -> Option<&[f64]> {
        let n_x = self.sweep.n_x;
        (self.has_acceleration.get(k) == Some(&true)).then(|| &self.xddot[k * n_x..(k + 1) * n_x])
    }

    /// Rotation, angular velocity and angular acceleration per unit input of every moving
    /// body (file order), relative to the ground.
    pub fn body_motion(&self, mech: &Mechanism) -> Vec<BodyMotion> {
        let s = &self.sweep;
        let x0 = mech.initial_coordinates();
        // Inputs in increasing order, continued outwards from the one nearest phi = 0.
        let mut order: Vec<usize> = (0..s.len()).collect();
        order.sort_by(|&a, &b| s.phi[a].total_cmp(&s.phi[b]));
        let start = order.partition_point(|&k| s.phi[k] < 0.0);
        (0..mech.bodies.len())
            .filter(|&b| b != mech.ground)
            .map(|b| {
                let e0 = base_direction(mech, b, &x0);
                let principal: Vec<f64> = (0..s.len())
                    .map(|k| rotation(e0, base_direction(mech, b, s.pose(k))))
                    .collect();
                let mut angle = principal.clone();
                let tau = std::f64::consts::TAU;
                let mut continue_from = |ks: &mut dyn Iterator<Item = &usize>| {
                    let mut prev: Option<f64> = None;
                    for &k in ks {
                        let a = principal[k];
                        angle[k] = match prev {
                            None => a,
                            Some(p) => a + tau * ((p - a) / tau).round(),
                        };
                        prev = Some(angle[k]);
                    }
                };
                continue_from(&mut order[start..].iter());
                // Downwards from the first input below zero, continuing the first at or above.
                let mut down: Vec<usize> = order[..start].iter().rev().copied().collect();
                if let Some(&first) = order.get(start) {
                    down.insert(0, first);
                }
                continue_from(&mut down.iter());
                let omega = (0..s.len())
                    .map(|k| {
                        s.has_velocity[k].then(|| {
                            let e = base_direction(mech, b, s.pose(k));
                            angular_rate(e, base_direction(mech, b, s.velocity(k)))
                        })
                    })
                    .collect();
                let alpha = (0..s.len())
                    .map(|k| {
                        self.acceleration(k).map(|a| {
                            let e = base_direction(mech, b, s.pose(k));
                            let de = base_direction(mech, b, s.velocity(k));
                            angular_acceleration(e, de, base_direction(mech, b, a))
                        })
                    })
                    .collect();
                BodyMotion {
                    body: b,
                    angle,
                    omega,
                    alpha,
                }
            })
            .collect()
    }

    /// The transmission angle at every joint of two moving binary links
    /// ([`Mechanism::transmission_joints`]), per input.
    pub fn transmission(&self, mech: &Mechanism) -> Vec<Transmission> {
        let s = &self.sweep;
        mech.transmission_joints()
            .into_iter()
            .map(|(j, a, b)| Transmission {
                joint: (j, a, b),
                angle: (0..s.len())
                    .map(|k| s.assembled[k].then(|| transmission_angle(s.pose(k), j, a, b)))
                    .collect(),
            })
            .collect()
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
