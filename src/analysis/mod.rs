//! Analysis: sweep a mechanism over the requested inputs, evaluate the requested instant
//! centres at every input and summarise what happened; stored ([`analyze`]) or handed over
//! input by input as the sweep goes ([`analyze_streamed`]).

use std::ops::ControlFlow;

pub mod straight_line;

use straight_line::{StraightLineBuilder, StraightLineFit, StraightLineWindow};

use crate::kinematics::constraints::InputKind;
use crate::kinematics::dyads::DyadJoint;
use crate::kinematics::icr::{Icr, IcrSolver};
use crate::kinematics::mechanism::Mechanism;
use crate::kinematics::motion::{
    angular_acceleration, angular_rate, base_direction, rotation, TransmissionAt,
};
use crate::kinematics::sweep::{Sweep, SweepRow, Sweeper};
use crate::numeric::planar::{point, rotate};

/// What to analyse: the inputs to sweep and the centres to report. Kept apart from the
/// mechanism, so one mechanism serves many requests.
///
/// ```
/// use centrode::analysis::{analyze, AnalysisRequest};
/// use centrode::kinematics::MechanismBuilder;
///
/// let mech = MechanismBuilder::new()
///     .fixed("A", 0.0, 0.0)
///     .fixed("D", 4.0, 0.0)
///     .point("B", 0.0, 1.0)
///     .point("C", 3.5, 3.0)
///     .body("ground", ["A", "D"])
///     .body("crank", ["A", "B"])
///     .body("coupler", ["B", "C"])
///     .body("rocker", ["D", "C"])
///     .drive_relative("crank", "ground")
///     .build()?;
/// let (coupler, ground) = (mech.body_index("coupler").unwrap(), mech.body_index("ground").unwrap());
/// // A full turn of the crank in 10-degree steps, with the coupler's centre in the ground.
/// let request = AnalysisRequest::degrees(0.0, 360.0, 10.0).with_centre(coupler, ground);
/// let analysis = analyze(&mech, &request);
/// assert_eq!(analysis.summary().inputs, 37);
/// assert_eq!(analysis.summary().assembled, 37);
/// # Ok::<(), centrode::error::MechanismError>(())
/// ```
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
    /// Whether to compute every moving body's rotation from its initial pose
    /// ([`AnalysedRow::angles`]; empty otherwise).
    pub angles: bool,
    /// The input's speed (rad/s) and acceleration (rad/s^2) that turn the derivatives per
    /// unit input into time derivatives; None: per unit input.
    pub input_speed: Option<InputSpeed>,
    /// A point that should move on a straight line over a window of the inputs: the
    /// summary fits its least-squares line and gives the deviation ([`Summary::straight_line`]).
    pub straight_line: Option<StraightLineWindow>,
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

    /// Adds the rotation of every moving body from its initial pose.
    pub fn with_angles(mut self) -> AnalysisRequest {
        self.angles = true;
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

/// An input as files and reports show it: degrees for an angle (see [`input_degrees`]), the
/// length itself for a length (-0 as 0).
pub fn shown_input(kind: InputKind, phi: f64) -> f64 {
    match kind {
        InputKind::Angle => input_degrees(phi),
        InputKind::Length => as_given(phi),
    }
}

/// The unit of an input as shown: `deg` for an angle, the file's length unit for a length
/// (empty where the file gives none).
pub fn input_unit(kind: InputKind, units: &str) -> &str {
    match kind {
        InputKind::Angle => "deg",
        InputKind::Length => units,
    }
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
#[derive(Debug, Clone, Default)]
pub struct Analysis {
    /// Poses, velocities per unit input and residuals at every input.
    pub sweep: Sweep,
    /// The centres evaluated, `(body, relative_to)`, in the order of each input's centres.
    pub pairs: Vec<(usize, usize)>,
    /// `centres[k * pairs.len() + r]`: requested centre r at input k, in its frame (Undefined
    /// where not assembled); see [`Analysis::centres_at`].
    pub centres: Vec<Icr>,
    /// The same centres in the ground's frame, laid out alike; empty where every centre is in
    /// the ground's frame (they are then `centres`).
    pub ground_centres: Vec<Icr>,
    /// Per centre, the frame it is expressed in (None: the ground's).
    pub frames: Vec<Option<usize>>,
    /// Accelerations per unit input, `n_x` per input (empty unless requested; zero where not
    /// available).
    pub xddot: Vec<f64>,
    /// Whether entry k of `xddot` holds an acceleration (requested, assembled, Phi_q regular).
    pub has_acceleration: Vec<bool>,
    /// Rotation of every moving body from its initial pose (see [`AnalysedRow::angles`]),
    /// radians, [`Mechanism::moving_bodies`]`().len()` per input (empty unless requested).
    pub angles: Vec<f64>,
    /// Length scale used for the tolerances.
    pub length: f64,
    /// What the inputs measure (radians of an angle, or a length).
    pub input: InputKind,
    /// The request's straight-line window ([`AnalysisRequest::straight_line`]), which
    /// [`Analysis::summary_of`] fits.
    pub straight_line: Option<StraightLineWindow>,
}

/// A body's rotation from its initial pose and its rates, per input of an analysis.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyMotion {
    /// The body (index).
    pub body: usize,
    /// Rotation from the initial pose, radians (see [`AnalysedRow::angles`]).
    pub angle: Vec<f64>,
    /// Angular velocity per unit input, d theta / d phi (None where there is no velocity).
    pub omega: Vec<Option<f64>>,
    /// Angular acceleration per unit input, d^2 theta / d phi^2 (None where there is none).
    pub alpha: Vec<Option<f64>>,
}

/// The transmission angle at a joint of two moving binary links or at a slide's pin, per
/// input.
#[derive(Debug, Clone, PartialEq)]
pub struct Transmission {
    /// Where it is measured.
    pub at: crate::kinematics::motion::TransmissionAt,
    /// Radians in [0, pi], per input (None where not assembled).
    pub angle: Vec<Option<f64>>,
}

/// One analysed input, as [`analyze_streamed`] hands it over (and [`Analysis::row`] reads it
/// back): the whole mechanism's coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnalysedRow<'a> {
    /// Index of the input in the request.
    pub k: usize,
    /// The input, radians.
    pub phi: f64,
    /// The pose (the closest configuration where not assembled).
    pub x: &'a [f64],
    /// Velocity per unit input (None where not assembled or Phi_q is singular).
    pub xdot: Option<&'a [f64]>,
    /// Acceleration per unit input (None unless requested and available).
    pub xddot: Option<&'a [f64]>,
    /// 1/2 |Phi|^2 at the pose.
    pub residual: f64,
    /// Whether the pose lies on the branch of the initial configuration.
    pub assembled: bool,
    /// The requested centres, each in its frame (Undefined where not assembled).
    pub centres: &'a [Icr],
    /// The same centres in the ground's frame.
    pub ground_centres: &'a [Icr],
    /// Rotation of every moving body ([`Mechanism::moving_bodies`] order) from its initial
    /// pose, radians, continued from 0 at phi = 0 along each walk (upwards through the
    /// inputs at or above 0, downwards through those below), so a crank that turns once
    /// reaches 2 pi (empty unless [`AnalysisRequest::angles`]).
    pub angles: &'a [f64],
}

/// The rotation of every moving body from its initial pose, continued from pose to pose
/// along the walks of a sweep (rows in the order of [`walk_order`]; where the walk below 0
/// starts or ends, the rotations start again from 0 at the initial pose).
struct Rotations {
    /// The moving bodies and their base directions at the initial pose.
    bodies: Vec<usize>,
    e0: Vec<crate::numeric::planar::Vec2>,
    /// The rotations continued along the current walk, and whether it is the walk below 0.
    angles: Vec<f64>,
    below: bool,
}

impl Rotations {
    fn new(mech: &Mechanism, x0: &[f64]) -> Rotations {
        let bodies = mech.moving_bodies();
        Rotations {
            e0: bodies
                .iter()
                .map(|&b| base_direction(mech, b, x0))
                .collect(),
            angles: vec![0.0; bodies.len()],
            below: false,
            bodies,
        }
    }

    /// The rotations at pose `x` of input `phi`, the next in walk order.
    fn next(&mut self, mech: &Mechanism, phi: f64, x: &[f64]) -> &[f64] {
        if self.below != (phi < 0.0) {
            self.below = !self.below;
            self.angles.fill(0.0);
        }
        let tau = std::f64::consts::TAU;
        for ((angle, &b), &e0) in self.angles.iter_mut().zip(&self.bodies).zip(&self.e0) {
            let a = rotation(e0, base_direction(mech, b, x));
            *angle = a + tau * ((*angle - a) / tau).round();
        }
        &self.angles
    }
}

/// The per-input work of an analysis: the residual, accelerations, centres and (if asked)
/// continued body rotations of each pose a sweep reached, on buffers reused from input to
/// input.
struct Analyser<'m, 's> {
    mech: &'m Mechanism,
    /// Evaluates residuals and accelerations (not the one sweeping when streamed).
    sweeper: &'s mut Sweeper,
    icr: &'s mut IcrSolver,
    pairs: Vec<(usize, usize)>,
    frames: Vec<Option<usize>>,
    framed: bool,
    accelerations: bool,
    x0: Vec<f64>,
    length: f64,
    xddot: Vec<f64>,
    centres: Vec<Icr>,
    ground: Vec<Icr>,
    rotations: Option<Rotations>,
}

impl<'m, 's> Analyser<'m, 's> {
    fn new(
        mech: &'m Mechanism,
        request: &AnalysisRequest,
        angles: bool,
        sweeper: &'s mut Sweeper,
        icr: &'s mut IcrSolver,
    ) -> Analyser<'m, 's> {
        let pairs = request.centres.clone();
        let frames: Vec<Option<usize>> = (0..pairs.len()).map(|r| request.frame(r)).collect();
        let x0 = mech.initial_coordinates();
        Analyser {
            mech,
            length: sweeper.solver.length,
            sweeper,
            icr,
            framed: frames.iter().any(Option::is_some),
            frames,
            accelerations: request.accelerations,
            xddot: vec![0.0; x0.len()],
            rotations: angles.then(|| Rotations::new(mech, &x0)),
            x0,
            centres: vec![Icr::Undefined; pairs.len()],
            ground: vec![Icr::Undefined; pairs.len()],
            pairs,
        }
    }

    /// Analyses the sweep's row `r` (rows in the order of [`walk_order`]), its Kennedy
    /// centres found here or given in `kennedy` (as [`IcrSolver::kennedy_poses_stored`] gives
    /// them for the pairs, at this pose) and its residual, where assembled, found here or
    /// given in `residual` (as [`Sweeper::residual_values`] gives it).
    fn row<'a>(
        &'a mut self,
        r: &SweepRow<'a>,
        kennedy: Option<&[Option<crate::numeric::planar::Vec3>]>,
        residual: Option<f64>,
    ) -> AnalysedRow<'a> {
        let residual = match (r.assembled, residual) {
            (true, Some(v)) => v,
            (true, None) => self.sweeper.residual_value_of_input(r.x, r.k, r.phi),
            (false, _) => r.residual,
        };
        let has_acceleration = match r.xdot {
            Some(v) if self.accelerations => self
                .sweeper
                .acceleration(r.x, r.phi, v, &mut self.xddot)
                .is_ok(),
            _ => false,
        };
        if r.assembled {
            let length = self.length;
            match kennedy {
                Some(kennedy) => centres_from_kennedy(
                    self.icr,
                    &self.pairs,
                    kennedy,
                    (r.x, r.xdot),
                    length,
                    &mut self.ground,
                ),
                None => {
                    self.icr.kennedy(r.x, length);
                    for (c, &(i, j)) in self.ground.iter_mut().zip(&self.pairs) {
                        *c = self.icr.centre(i, j, r.x, r.xdot, length);
                    }
                }
            }
        } else {
            self.ground.fill(Icr::Undefined);
        }
        for ((c, &g), &f) in self.centres.iter_mut().zip(&self.ground).zip(&self.frames) {
            *c = match f {
                Some(f) if r.assembled => in_frame(self.mech, f, &self.x0, r.x, g),
                _ => g,
            };
        }
        AnalysedRow {
            k: r.k,
            phi: r.phi,
            x: r.x,
            xdot: r.xdot,
            xddot: has_acceleration.then_some(&self.xddot[..]),
            residual,
            assembled: r.assembled,
            centres: &self.centres,
            ground_centres: if self.framed {
                &self.ground
            } else {
                &self.centres
            },
            angles: match &mut self.rotations {
                Some(rot) => rot.next(self.mech, r.phi, r.x),
                None => &[],
            },
        }
    }
}

/// The centres of `pairs` at pose (x, xdot) into `out`: each pair's Kennedy centre (as
/// [`IcrSolver::kennedy_poses_stored`] gives it, units of `length`) where found, its velocity
/// centre otherwise.
#[inline(always)]
fn centres_from_kennedy(
    icr: &IcrSolver,
    pairs: &[(usize, usize)],
    kennedy: &[Option<crate::numeric::planar::Vec3>],
    (x, xdot): (&[f64], Option<&[f64]>),
    length: f64,
    out: &mut [Icr],
) {
    for ((c, &(i, j)), h) in out.iter_mut().zip(pairs).zip(kennedy) {
        let h = h.map(|h| Icr::from_homogeneous(h, length));
        *c = icr.centre_from(h, i, j, x, xdot, length);
    }
}

/// The inputs of `phi` in the order of the walks of a sweep: those below 0 downwards, then
/// those at or above 0 upwards (ties in the order given).
pub fn walk_order(phi: &[f64]) -> Vec<usize> {
    if phi.is_sorted_by(|a, b| a.total_cmp(b).is_le()) {
        // Inputs in ascending order (as a range gives them): no sort.
        let split = phi.partition_point(|&p| p < 0.0);
        return (0..split).rev().chain(split..phi.len()).collect();
    }
    let mut order: Vec<usize> = (0..phi.len()).collect();
    order.sort_by(|&a, &b| phi[a].total_cmp(&phi[b]));
    let split = order.partition_point(|&k| phi[k] < 0.0);
    order[..split].reverse();
    order
}

/// Sweeps the request's inputs on the branch of the initial configuration, evaluates the
/// requested centres and hands each input's analysis to `row` as the sweep reaches it,
/// without storing the sweep: a sweep of any length runs in constant memory (beyond the
/// inputs themselves). The rows come in the order of [`walk_order`]; stops, returning Break,
/// when `row` does. The rows are those of [`analyze`], bit for bit.
///
/// ```
/// use std::ops::ControlFlow;
/// use centrode::analysis::{analyze_streamed, AnalysisRequest};
/// use centrode::kinematics::MechanismBuilder;
///
/// let mech = MechanismBuilder::new()
///     .fixed("A", 0.0, 0.0)
///     .fixed("D", 4.0, 0.0)
///     .point("B", 0.0, 1.0)
///     .point("C", 3.5, 3.0)
///     .body("ground", ["A", "D"])
///     .body("crank", ["A", "B"])
///     .body("coupler", ["B", "C"])
///     .body("rocker", ["D", "C"])
///     .drive_relative("crank", "ground")
///     .build()?;
/// // The highest point C reaches over a million inputs, without storing the sweep.
/// let c = mech.point_index("C").unwrap();
/// let request = AnalysisRequest::degrees(-180.0, 180.0, 0.00036);
/// let mut highest = f64::NEG_INFINITY;
/// let _ = analyze_streamed(&mech, &request, |row| {
///     highest = highest.max(row.x[2 * c + 1]);
///     ControlFlow::Continue(())
/// });
/// assert!(highest > 3.0);
/// # Ok::<(), centrode::error::MechanismError>(())
/// ```
pub fn analyze_streamed(
    mech: &Mechanism,
    request: &AnalysisRequest,
    row: impl FnMut(&AnalysedRow) -> ControlFlow<()>,
) -> ControlFlow<()> {
    analyze_streamed_with(mech, request, request.angles, row)
}

/// [`analyze_streamed`], with the body rotations computed when `angles` (whatever the
/// request says: the analysis table asks for them by its columns).
pub(crate) fn analyze_streamed_with(
    mech: &Mechanism,
    request: &AnalysisRequest,
    angles: bool,
    mut row: impl FnMut(&AnalysedRow) -> ControlFlow<()>,
) -> ControlFlow<()> {
    let mut sweeper = Sweeper::new(mech);
    let mut evaluator = Sweeper::new(mech);
    let mut icr = IcrSolver::for_pairs(mech, &request.centres);
    let mut analyser = Analyser::new(mech, request, angles, &mut evaluator, &mut icr);
    sweeper.run_streamed(&request.phi, |r| row(&analyser.row(&r, None, None)))
}

/// Sweeps the request's inputs on the branch of the initial configuration and evaluates the
/// requested centres (an [`Analyzer`] made for this one analysis).
pub fn analyze(mech: &Mechanism, request: &AnalysisRequest) -> Analysis {
    Analyzer::new(mech).analyze(request)
}

/// Analyses of one mechanism, one request after another, on buffers kept from call to call:
/// the sweeper with its closed-form plans and the inputs' (sin, cos), the centre solver of the
/// last pairs, and (with [`Analyzer::analyze_into`]) the analysis itself, so that repeated
/// analyses allocate nothing once the sizes are reached.
///
/// ```
/// use centrode::analysis::{Analysis, AnalysisRequest, Analyzer};
/// use centrode::kinematics::MechanismBuilder;
///
/// let mech = MechanismBuilder::new()
///     .fixed("A", 0.0, 0.0)
///     .fixed("D", 4.0, 0.0)
///     .point("B", 0.0, 1.0)
///     .point("C", 3.5, 3.0)
///     .body("ground", ["A", "D"])
///     .body("crank", ["A", "B"])
///     .body("coupler", ["B", "C"])
///     .body("rocker", ["D", "C"])
///     .drive_relative("crank", "ground")
///     .build()?;
/// let mut analyzer = Analyzer::new(&mech);
/// let mut analysis = Analysis::default();
/// for step in [10.0, 5.0, 1.0] {
///     analyzer.analyze_into(&AnalysisRequest::degrees(0.0, 360.0, step), &mut analysis);
///     assert_eq!(analysis.summary().assembled, analysis.sweep.len());
/// }
/// # Ok::<(), centrode::error::MechanismError>(())
/// ```
pub struct Analyzer<'m> {
    mech: &'m Mechanism,
    sweeper: Sweeper,
    /// The centre solver and the pairs it was made for.
    icr: Option<(Vec<(usize, usize)>, IcrSolver)>,
    /// The Kennedy centres of the pairs at every pose of the last sweep.
    kennedy: Vec<Option<crate::numeric::planar::Vec3>>,
    /// The residual of every pose of the last sweep.
    residuals: Vec<f64>,
}

impl<'m> Analyzer<'m> {
    /// An analyzer of `mech`.
    pub fn new(mech: &'m Mechanism) -> Analyzer<'m> {
        Analyzer {
            mech,
            sweeper: Sweeper::new(mech),
            icr: None,
            kennedy: Vec::new(),
            residuals: Vec::new(),
        }
    }

    /// The mechanism it analyses.
    pub fn mechanism(&self) -> &'m Mechanism {
        self.mech
    }

    /// The analysis of `request` ([`analyze`]).
    pub fn analyze(&mut self, request: &AnalysisRequest) -> Analysis {
        let mut out = Analysis::default();
        self.analyze_into(request, &mut out);
        out
    }

    /// The analysis of `request` into `out`, reusing its buffers: the same as [`analyze`],
    /// bit for bit.
    pub fn analyze_into(&mut self, request: &AnalysisRequest, out: &mut Analysis) {
        let mech = self.mech;
        out.straight_line = request.straight_line;
        self.sweeper.run(&request.phi, &mut out.sweep);
        let sweep = &mut out.sweep;
        let n = sweep.len();
        let n_x = sweep.n_x;
        if self.icr.as_ref().is_none_or(|(p, _)| *p != request.centres) {
            let solver = IcrSolver::for_pairs(mech, &request.centres);
            self.icr = Some((request.centres.clone(), solver));
        }
        let icr = &mut self.icr.as_mut().expect("made above").1;
        // Every pose's Kennedy centres at once, four poses per pass (the same bits as pose by
        // pose).
        let nc = request.centres.len();
        self.kennedy.clear();
        self.kennedy.resize(n * nc, None);
        icr.kennedy_poses_stored(
            &sweep.x,
            self.sweeper.solver.length,
            &request.centres,
            &mut self.kennedy,
        );
        // Every pose's residual at once, four poses per pass (the same bits as one by one).
        self.residuals.clear();
        self.residuals.resize(n, 0.0);
        self.sweeper
            .residual_values(&sweep.x, &request.phi, &mut self.residuals);
        let simple = !request.accelerations
            && !request.angles
            && (0..nc).all(|r| request.frame(r).is_none());
        if simple {
            // Centres in the ground's frame only, no rotations or accelerations: nothing
            // depends on the walk's order, so rows are taken as stored (the same values as the
            // general path below, bit for bit).
            let length = self.sweeper.solver.length;
            out.centres.clear();
            out.centres.resize(n * nc, Icr::Undefined);
            out.ground_centres.clear();
            out.angles.clear();
            out.xddot.clear();
            out.has_acceleration.clear();
            for k in 0..n {
                if !sweep.assembled[k] {
                    continue;
                }
                sweep.residual[k] = self.residuals[k];
                let x = &sweep.x[k * n_x..(k + 1) * n_x];
                let xdot = sweep.has_velocity[k].then(|| &sweep.xdot[k * n_x..(k + 1) * n_x]);
                centres_from_kennedy(
                    icr,
                    &request.centres,
                    &self.kennedy[k * nc..(k + 1) * nc],
                    (x, xdot),
                    length,
                    &mut out.centres[k * nc..(k + 1) * nc],
                );
            }
            out.length = length;
            out.input = mech.input_kind();
            out.frames.clear();
            out.frames.resize(nc, None);
            out.pairs.clear();
            out.pairs.extend_from_slice(&request.centres);
            return;
        }
        let mut analyser = Analyser::new(mech, request, request.angles, &mut self.sweeper, icr);
        let n_bodies = analyser.rotations.as_ref().map_or(0, |r| r.bodies.len());
        let refill = |v: &mut Vec<Icr>, len: usize| {
            v.clear();
            v.resize(len, Icr::Undefined);
        };
        refill(&mut out.centres, n * nc);
        refill(
            &mut out.ground_centres,
            if analyser.framed { n * nc } else { 0 },
        );
        out.angles.clear();
        out.angles.resize(n * n_bodies, 0.0);
        out.xddot.clear();
        out.has_acceleration.clear();
        if request.accelerations {
            out.xddot.resize(n * n_x, 0.0);
            out.has_acceleration.resize(n, false);
        }
        for k in walk_order(&request.phi) {
            let r = SweepRow {
                k,
                phi: sweep.phi[k],
                x: sweep.pose(k),
                xdot: sweep.has_velocity[k].then(|| sweep.velocity(k)),
                residual: sweep.residual[k],
                assembled: sweep.assembled[k],
            };
            let a = analyser.row(
                &r,
                Some(&self.kennedy[k * nc..(k + 1) * nc]),
                Some(self.residuals[k]),
            );
            let residual = a.residual;
            if let Some(dd) = a.xddot {
                out.xddot[k * n_x..(k + 1) * n_x].copy_from_slice(dd);
                out.has_acceleration[k] = true;
            }
            out.centres[k * nc..(k + 1) * nc].copy_from_slice(a.centres);
            if !out.ground_centres.is_empty() {
                out.ground_centres[k * nc..(k + 1) * nc].copy_from_slice(a.ground_centres);
            }
            out.angles[k * n_bodies..(k + 1) * n_bodies].copy_from_slice(a.angles);
            sweep.residual[k] = residual;
        }
        out.length = analyser.length;
        out.input = mech.input_kind();
        out.frames = analyser.frames;
        out.pairs = analyser.pairs;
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

    /// The requested centres at input k, each in its frame.
    pub fn centres_at(&self, k: usize) -> &[Icr] {
        let nc = self.pairs.len();
        &self.centres[k * nc..(k + 1) * nc]
    }

    /// The requested centres at input k in the ground's frame.
    pub fn ground_centres_at(&self, k: usize) -> &[Icr] {
        let nc = self.pairs.len();
        match self.ground_centres.is_empty() {
            true => self.centres_at(k),
            false => &self.ground_centres[k * nc..(k + 1) * nc],
        }
    }

    /// Entry k as [`analyze_streamed`] hands it over.
    pub fn row(&self, k: usize) -> AnalysedRow<'_> {
        let s = &self.sweep;
        let nb = self.angles.len() / s.len().max(1);
        AnalysedRow {
            k,
            phi: s.phi[k],
            x: s.pose(k),
            xdot: s.has_velocity[k].then(|| s.velocity(k)),
            xddot: self.acceleration(k),
            residual: s.residual[k],
            assembled: s.assembled[k],
            centres: self.centres_at(k),
            ground_centres: self.ground_centres_at(k),
            angles: &self.angles[k * nb..(k + 1) * nb],
        }
    }

    /// Rotation, angular velocity and angular acceleration per unit input of every moving
    /// body ([`Mechanism::moving_bodies`] order), relative to the ground (the rotations
    /// computed here where the request did not ask for them).
    pub fn body_motion(&self, mech: &Mechanism) -> Vec<BodyMotion> {
        let s = &self.sweep;
        let bodies = mech.moving_bodies();
        let computed;
        let angles = if self.angles.len() == s.len() * bodies.len() {
            &self.angles
        } else {
            let mut rot = Rotations::new(mech, &mech.initial_coordinates());
            let mut all = vec![0.0; s.len() * bodies.len()];
            for k in walk_order(&s.phi) {
                let nb = bodies.len();
                all[k * nb..(k + 1) * nb].copy_from_slice(rot.next(mech, s.phi[k], s.pose(k)));
            }
            computed = all;
            &computed
        };
        let nb = bodies.len();
        bodies
            .into_iter()
            .enumerate()
            .map(|(m, b)| BodyMotion {
                body: b,
                angle: (0..s.len()).map(|k| angles[k * nb + m]).collect(),
                omega: (0..s.len())
                    .map(|k| self.row(k).xdot.map(|v| body_rate(mech, b, s.pose(k), v)))
                    .collect(),
                alpha: (0..s.len())
                    .map(|k| {
                        let r = self.row(k);
                        r.xdot
                            .zip(r.xddot)
                            .map(|(v, a)| body_acceleration(mech, b, r.x, v, a))
                    })
                    .collect(),
            })
            .collect()
    }

    /// The transmission angle at every joint of two moving binary links and at every slide's
    /// pin on a binary link ([`Mechanism::transmissions`]), per input.
    pub fn transmission(&self, mech: &Mechanism) -> Vec<Transmission> {
        let s = &self.sweep;
        mech.transmissions()
            .into_iter()
            .map(|at| Transmission {
                at,
                angle: (0..s.len())
                    .map(|k| s.assembled[k].then(|| at.angle(s.pose(k))))
                    .collect(),
            })
            .collect()
    }

    /// Summarises the sweep.
    pub fn summary(&self) -> Summary {
        self.summarise(
            SummaryBuilder::new(self.sweep.len(), self.pairs.len()).with_input(self.input),
        )
    }

    /// Summarises the sweep of `mech` with the travel of its slides ([`Summary::slides`]),
    /// the range of its transmission angles ([`Summary::transmissions`]) and the request's
    /// straight-line fit ([`Summary::straight_line`]).
    pub fn summary_of(&self, mech: &Mechanism) -> Summary {
        self.summarise(
            SummaryBuilder::new(self.sweep.len(), self.pairs.len())
                .for_mechanism(mech)
                .with_straight_line(self.straight_line),
        )
    }

    fn summarise(&self, mut b: SummaryBuilder) -> Summary {
        for k in walk_order(&self.sweep.phi) {
            b.add(&self.row(k));
        }
        b.finish()
    }
}

/// Angular velocity per unit input of body `b` at pose `x` with velocity `xdot`.
pub fn body_rate(mech: &Mechanism, b: usize, x: &[f64], xdot: &[f64]) -> f64 {
    angular_rate(base_direction(mech, b, x), base_direction(mech, b, xdot))
}

/// Angular acceleration per unit input of body `b` at pose `x` with velocity `xdot` and
/// acceleration `xddot`.
pub fn body_acceleration(
    mech: &Mechanism,
    b: usize,
    x: &[f64],
    xdot: &[f64],
    xddot: &[f64],
) -> f64 {
    angular_acceleration(
        base_direction(mech, b, x),
        base_direction(mech, b, xdot),
        base_direction(mech, b, xddot),
    )
}

/// A contiguous run of assembled inputs, as shown ([`shown_input`]: degrees for an angle
/// input, the length unit for a length).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// First input of the run.
    pub from: f64,
    /// Last input of the run.
    pub to: f64,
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
    /// Largest residual 1/2 |Phi|^2 and the input (degrees) where it occurs (the first such
    /// input in the request; (0, 0) for no input).
    pub largest_residual: (f64, f64),
    /// Per requested centre: inputs (degrees, increasing) where it is at infinity.
    pub at_infinity: Vec<Vec<f64>>,
    /// Per requested centre: inputs (degrees, increasing) where it is undefined although
    /// assembled.
    pub undefined: Vec<Vec<f64>>,
    /// Per slide of the mechanism (with [`SummaryBuilder::with_slides`]): its pin's travel
    /// along the guide over the assembled inputs; None where it never assembles.
    pub slides: Vec<Option<SlideTravel>>,
    /// Per transmission joint (with [`SummaryBuilder::with_transmissions`]): the smallest
    /// and largest transmission angle over the assembled inputs, radians, with the inputs
    /// (as shown) where they are reached first; None where it never assembles.
    pub transmissions: Vec<(TransmissionAt, Option<TransmissionRange>)>,
    /// Inputs (as shown, increasing) off the branch of the initial pose where the closest
    /// configuration has a residual below [`OTHER_MODE_RESIDUAL`] L^4 (with
    /// [`SummaryBuilder::for_mechanism`]): the mechanism assembles there, in another assembly
    /// mode (a dyad flipped), which the sweep does not follow.
    pub other_mode: Vec<f64>,
    /// Where the branch of the initial pose ends within the inputs swept (with
    /// [`SummaryBuilder::for_mechanism`]), in walk order: the last assembled input and the
    /// dyad of the closed-form plan nearest alignment there (the one that toggles: crank and
    /// coupler, or coupler and rocker, in line), with its clearance (length unit).
    pub branch_ends: Vec<BranchEnd>,
    /// How straight the request's straight-line point moved over its window (with
    /// [`SummaryBuilder::with_straight_line`]).
    pub straight_line: Option<StraightLineFit>,
}

/// The end of a branch: its last assembled input (as shown) and the dyad that aligns there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BranchEnd {
    /// The last assembled input before the branch ends.
    pub at: f64,
    /// The dyad nearest alignment at that pose and its clearance (None: the topology has no
    /// closed-form plan to name one).
    pub dyad: Option<(DyadJoint, f64)>,
}

/// A closest configuration off the branch with 1/2 |Phi|^2 below this times L^4 assembles
/// (in another assembly mode): the position solver's own tolerance, |Phi| <= 1e-10 L^2,
/// with room for a few rows.
pub const OTHER_MODE_RESIDUAL: f64 = 1e-18;

/// Whether a row off the branch of the initial pose assembles in another assembly mode: not
/// `assembled` (on the branch) and its closest configuration's residual below
/// [`OTHER_MODE_RESIDUAL`] L^4, L the mechanism's length scale.
pub fn in_other_mode(mech: &Mechanism, assembled: bool, residual: f64) -> bool {
    !assembled && residual < OTHER_MODE_RESIDUAL * mech.length_scale().powi(4)
}

/// The smallest and largest transmission angle at a joint (radians), each with the input (as
/// shown) where it is reached first.
pub type TransmissionRange = [(f64, f64); 2];

/// The travel of a slide's pin along its guide: s = (p - a) . e / |e| - s0 in the guide's
/// own frame (e = b - a, s0 its value at the initial pose), over the assembled inputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlideTravel {
    /// The least travel (length unit, towards `b` positive) and the input where it is
    /// reached first (degrees).
    pub min: (f64, f64),
    /// The greatest travel and its input.
    pub max: (f64, f64),
}

impl SlideTravel {
    /// The stroke, max - min (length unit).
    pub fn stroke(&self) -> f64 {
        self.max.0 - self.min.0
    }

    /// Over a full turn of the input: the input angles (degrees) from the least travel to
    /// the greatest and back, whose ratio is the quick-return (time) ratio at a constant
    /// input speed.
    pub fn strokes_deg(&self) -> (f64, f64) {
        let forward = (self.max.1 - self.min.1).rem_euclid(360.0);
        (forward, 360.0 - forward)
    }
}

/// The travel s of a slide's pin at pose `x` ([`SlideTravel`]), without s0.
pub(crate) fn slide_position(x: &[f64], (p, a, b): (usize, usize, usize)) -> f64 {
    crate::numeric::planar::along_and_off(point(x, p), point(x, a), point(x, b)).0
}

/// What one walk of a sweep found, in its order.
#[derive(Debug, Clone, Default)]
struct WalkSummary {
    /// Whether the first input of the walk (the one nearest 0) assembled.
    first_assembled: Option<bool>,
    open: bool,
    ranges: Vec<Range>,
    at_infinity: Vec<Vec<f64>>,
    undefined: Vec<Vec<f64>>,
}

/// Builds a [`Summary`] from the rows of a sweep handed over in the order of [`walk_order`]
/// (by [`analyze_streamed`], or replayed from an [`Analysis`]).
#[derive(Debug, Clone)]
pub struct SummaryBuilder {
    inputs: usize,
    assembled: usize,
    /// The walk downwards (inputs below 0) and upwards.
    down: WalkSummary,
    up: WalkSummary,
    /// Largest residual, its input's index and degrees.
    largest: Option<(f64, usize, f64)>,
    /// The slides (pin, a, b) and their travel at the initial pose.
    slides: Vec<((usize, usize, usize), f64)>,
    travel: Vec<Option<SlideTravel>>,
    /// What the inputs measure (how they are shown).
    input: InputKind,
    /// The transmission joints and their ranges so far.
    transmissions: Vec<(TransmissionAt, Option<TransmissionRange>)>,
    /// 1/2 |Phi|^2 below which a pose off the branch assembles (0: not looked for), and the
    /// inputs of the walks down and up where one does.
    other_mode_below: f64,
    other_down: Vec<f64>,
    other_up: Vec<f64>,
    /// The dyads of the closed-form plan, the last assembled row of each walk (its input and
    /// the nearest dyad to alignment), and the branch ends found.
    dyads: Vec<DyadJoint>,
    last_down: Option<BranchEnd>,
    last_up: Option<BranchEnd>,
    ends_down: Vec<BranchEnd>,
    ends_up: Vec<BranchEnd>,
    /// The straight-line point's positions over its window.
    straight: Option<StraightLineBuilder>,
}

impl SummaryBuilder {
    /// A summary of `inputs` inputs with `centres` requested centres.
    pub fn new(inputs: usize, centres: usize) -> SummaryBuilder {
        let walk = WalkSummary {
            at_infinity: vec![Vec::new(); centres],
            undefined: vec![Vec::new(); centres],
            ..WalkSummary::default()
        };
        SummaryBuilder {
            inputs,
            assembled: 0,
            down: walk.clone(),
            up: walk,
            largest: None,
            slides: Vec::new(),
            travel: Vec::new(),
            input: InputKind::Angle,
            transmissions: Vec::new(),
            other_mode_below: 0.0,
            other_down: Vec::new(),
            other_up: Vec::new(),
            dyads: Vec::new(),
            last_down: None,
            last_up: None,
            ends_down: Vec::new(),
            ends_up: Vec::new(),
            straight: None,
        }
    }

    /// Also how straight a point moves over a window of the inputs
    /// ([`Summary::straight_line`]; nothing for None).
    pub fn with_straight_line(mut self, window: Option<StraightLineWindow>) -> SummaryBuilder {
        self.straight = window.map(StraightLineBuilder::new);
        self
    }

    /// Everything `mech` adds to a summary: its input's kind, its slides' travel, its
    /// transmission angles' ranges and the inputs where it assembles in another mode.
    pub fn for_mechanism(self, mech: &Mechanism) -> SummaryBuilder {
        let mut b = self
            .with_slides(mech)
            .with_transmissions(mech.transmissions());
        b.other_mode_below = OTHER_MODE_RESIDUAL * mech.length_scale().powi(4);
        b.dyads = mech.dyad_joints();
        b
    }

    /// Also the range of the transmission angle at each of `joints`
    /// ([`Summary::transmissions`]).
    pub fn with_transmissions(mut self, joints: Vec<TransmissionAt>) -> SummaryBuilder {
        self.transmissions = joints.into_iter().map(|at| (at, None)).collect();
        self
    }

    /// Inputs of this kind (shown in degrees for an angle, the default, as they are for a
    /// length).
    pub fn with_input(mut self, kind: InputKind) -> SummaryBuilder {
        self.input = kind;
        self
    }

    /// Also the travel of every slide of `mech` ([`Summary::slides`]), its inputs of
    /// `mech`'s kind.
    pub fn with_slides(mut self, mech: &Mechanism) -> SummaryBuilder {
        self.input = mech.input_kind();
        let x0 = mech.initial_coordinates();
        self.slides = mech
            .slides
            .iter()
            .map(|s| {
                let pab = (s.point, s.on.0, s.on.1);
                (pab, slide_position(&x0, pab))
            })
            .collect();
        self.travel = vec![None; self.slides.len()];
        self
    }

    /// The next row in walk order.
    pub fn add(&mut self, row: &AnalysedRow) {
        if let Some(b) = &mut self.straight {
            b.add(row.phi, row.x, row.assembled);
        }
        let d = shown_input(self.input, row.phi);
        let better = match self.largest {
            None => true,
            Some((r, k, _)) => row.residual > r || (row.residual == r && row.k < k),
        };
        if better {
            self.largest = Some((row.residual, row.k, d));
        }
        let w = if row.phi < 0.0 {
            &mut self.down
        } else {
            &mut self.up
        };
        w.first_assembled.get_or_insert(row.assembled);
        let (last, ends) = if row.phi < 0.0 {
            (&mut self.last_down, &mut self.ends_down)
        } else {
            (&mut self.last_up, &mut self.ends_up)
        };
        if !row.assembled {
            // The walk leaves its branch here: the last assembled row ends it.
            if let Some(end) = last.take() {
                ends.push(end);
            }
        } else {
            let dyad = self
                .dyads
                .iter()
                .map(|&j| (j, j.clearance(row.x).0))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            *last = Some(BranchEnd { at: d, dyad });
        }
        if !row.assembled {
            w.open = false;
            if row.residual < self.other_mode_below {
                if row.phi < 0.0 {
                    self.other_down.push(d);
                } else {
                    self.other_up.push(d);
                }
            }
            return;
        }
        self.assembled += 1;
        for (at, range) in self.transmissions.iter_mut() {
            let mu = at.cos(row.x).0.clamp(-1.0, 1.0).acos();
            match range {
                None => *range = Some([(mu, d), (mu, d)]),
                Some([lo, hi]) => {
                    if mu < lo.0 {
                        *lo = (mu, d);
                    }
                    if mu > hi.0 {
                        *hi = (mu, d);
                    }
                }
            }
        }
        for ((pab, s0), t) in self.slides.iter().zip(self.travel.iter_mut()) {
            let s = slide_position(row.x, *pab) - s0;
            match t {
                None => {
                    *t = Some(SlideTravel {
                        min: (s, d),
                        max: (s, d),
                    })
                }
                Some(t) => {
                    if s < t.min.0 {
                        t.min = (s, d);
                    }
                    if s > t.max.0 {
                        t.max = (s, d);
                    }
                }
            }
        }
        match (w.open, w.ranges.last_mut()) {
            (true, Some(r)) => r.to = d,
            _ => w.ranges.push(Range { from: d, to: d }),
        }
        w.open = true;
        for (r, c) in row.centres.iter().enumerate() {
            match c {
                Icr::AtInfinity { .. } => w.at_infinity[r].push(d),
                Icr::Undefined => w.undefined[r].push(d),
                Icr::Finite(_) => {}
            }
        }
    }

    /// The summary: the walk downwards reversed, joined to the walk upwards.
    pub fn finish(self) -> Summary {
        let SummaryBuilder {
            inputs,
            assembled,
            down,
            up,
            largest,
            travel,
            transmissions,
            mut other_down,
            other_up,
            ends_down,
            ends_up,
            straight,
            ..
        } = self;
        other_down.reverse();
        other_down.extend(other_up);
        let mut branch_ends = ends_down;
        branch_ends.reverse();
        branch_ends.extend(ends_up);
        let mut ranges: Vec<Range> = down
            .ranges
            .iter()
            .rev()
            .map(|r| Range {
                from: r.to,
                to: r.from,
            })
            .collect();
        let mut up_ranges = up.ranges.into_iter();
        if down.first_assembled == Some(true) && up.first_assembled == Some(true) {
            if let (Some(last), Some(first)) = (ranges.last_mut(), up_ranges.next()) {
                last.to = first.to;
            }
        }
        ranges.extend(up_ranges);
        let join = |down: Vec<Vec<f64>>, up: Vec<Vec<f64>>| -> Vec<Vec<f64>> {
            down.into_iter()
                .zip(up)
                .map(|(mut d, u)| {
                    d.reverse();
                    d.extend(u);
                    d
                })
                .collect()
        };
        Summary {
            inputs,
            assembled,
            assembled_ranges: ranges,
            largest_residual: largest.map_or((0.0, 0.0), |(r, _, d)| (r, d)),
            at_infinity: join(down.at_infinity, up.at_infinity),
            undefined: join(down.undefined, up.undefined),
            slides: travel,
            transmissions,
            other_mode: other_down,
            branch_ends,
            straight_line: straight.map(StraightLineBuilder::finish),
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

/// The range of the input over which a design moves from its initial pose (phi = 0) on one
/// branch: searched by continuation in steps of 1 degree up to a full turn either way, each
/// end then to 0.01 degree.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Branch {
    /// The lower end, degrees from the initial pose (-180 for a full turn).
    pub from_deg: f64,
    /// The upper end, degrees (180 for a full turn).
    pub to_deg: f64,
    /// Whether the input turns fully (a crank): the branch closes on itself.
    pub full_turn: bool,
}

/// Steps to a full turn in the search for a branch's ends, and steps of
/// [`Branch::RESOLUTION_DEG`] in each end's last degree.
const TURN_STEPS: usize = 360;
const FINE_STEPS: usize = 100;

impl Branch {
    /// How far (degrees) the true end may lie beyond a found one: the last assembled step of
    /// the fine search.
    pub const RESOLUTION_DEG: f64 = 1.0 / FINE_STEPS as f64;
}

/// The branch of `design`'s initial pose ([`Branch`]); None where that pose does not
/// assemble.
pub fn branch_of(design: &Mechanism) -> Option<Branch> {
    let coarse = analyze(
        design,
        &AnalysisRequest::degrees(-(TURN_STEPS as f64), TURN_STEPS as f64, 1.0),
    );
    let ok = |k: usize| coarse.sweep.assembled.get(k).copied().unwrap_or(false);
    let zero = TURN_STEPS;
    if !ok(zero) {
        return None;
    }
    let (mut up, mut down) = (zero, zero);
    while up < 2 * TURN_STEPS && ok(up + 1) {
        up += 1;
    }
    while down > 0 && ok(down - 1) {
        down -= 1;
    }
    if up - down >= TURN_STEPS {
        return Some(Branch {
            from_deg: -180.0,
            to_deg: 180.0,
            full_turn: true,
        });
    }
    // Each end to 0.01 degree: whole degrees from 0 to the last assembled one, then hundredths
    // of the next degree, by continuation from the initial pose.
    let end = |whole: usize, sign: f64| -> f64 {
        let mut phis: Vec<f64> = (0..=whole).map(|d| sign * d as f64).collect();
        phis.extend((1..=FINE_STEPS).map(|i| sign * (whole as f64 + i as f64 / FINE_STEPS as f64)));
        let request = AnalysisRequest {
            phi: phis.iter().map(|d| d.to_radians()).collect(),
            ..AnalysisRequest::default()
        };
        let fine = analyze(design, &request);
        let last = (0..phis.len())
            .take_while(|&k| fine.sweep.assembled[k])
            .last()
            .unwrap_or(0);
        phis[last]
    };
    // Short of a full turn, neither end reached the search's limit.
    let (to_deg, from_deg) = (end(up - zero, 1.0), end(zero - down, -1.0));
    Some(Branch {
        from_deg: as_given((from_deg * 100.0).round() / 100.0),
        to_deg: as_given((to_deg * 100.0).round() / 100.0),
        full_turn: false,
    })
}

/// The poses of many designs of one topology at the same inputs ([`paths`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Paths {
    /// Number of designs.
    pub designs: usize,
    /// Number of inputs.
    pub inputs: usize,
    /// Coordinates per pose (2 per point, the mechanism's order).
    pub n_x: usize,
    /// `x[(d * inputs + k) * n_x..][..n_x]`: design d's pose at input k (the closest
    /// configuration where not assembled).
    pub x: Vec<f64>,
    /// `assembled[d * inputs + k]`: whether that pose lies on the branch of design d's initial
    /// configuration.
    pub assembled: Vec<bool>,
}

/// Why a design of [`paths`] cannot be swept.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("design {design}: {message}")]
pub struct DesignError {
    /// The design's index.
    pub design: usize,
    /// What is wrong with it.
    pub message: String,
}

/// Sweeps every design of `designs` (initial coordinates, `n_x` per design in the mechanism's
/// order of points; the same topology, bodies and driver as `mech`) over the inputs `phis`
/// (radians) on the branch of its initial configuration, in parallel on the current rayon pool
/// (one sweeper per worker, reused from design to design: nothing is allocated per design).
/// Each design's poses are [`analyze`]'s for the mechanism with those coordinates, bit for
/// bit, whatever the number of threads. Every design is checked first: coordinates finite and
/// within 1e50, the points of each body apart by more than 1e-12 of the design's span (as a
/// problem file's).
pub fn paths(mech: &Mechanism, designs: &[f64], phis: &[f64]) -> Result<Paths, DesignError> {
    let never = std::sync::atomic::AtomicBool::new(false);
    paths_until(mech, designs, phis, &never).map(|p| p.expect("never interrupted"))
}

/// [`paths`], stopped when `interrupt` is set (checked before every design: each thread
/// finishes the design at hand); Ok(None) when stopped.
pub fn paths_until(
    mech: &Mechanism,
    designs: &[f64],
    phis: &[f64],
    interrupt: &std::sync::atomic::AtomicBool,
) -> Result<Option<Paths>, DesignError> {
    let n_x = 2 * mech.points.len();
    let nd = designs.len().checked_div(n_x).unwrap_or(0);
    let n = phis.len();
    let mut out = Paths {
        designs: nd,
        inputs: n,
        n_x,
        x: vec![0.0; nd * n * n_x],
        assembled: vec![false; nd * n],
    };
    let done = paths_into(
        mech,
        designs,
        phis,
        &mut out.x,
        &mut out.assembled,
        interrupt,
    )?;
    Ok(done.then_some(out))
}

/// [`paths_until`] into buffers the caller holds: `x` (designs x inputs x `n_x`, the layout of
/// [`Paths::x`]) and `assembled` (designs x inputs); true when every design was swept, false
/// when `interrupt` stopped it (the buffers then hold a part).
pub fn paths_into(
    mech: &Mechanism,
    designs: &[f64],
    phis: &[f64],
    x: &mut [f64],
    assembled: &mut [bool],
    interrupt: &std::sync::atomic::AtomicBool,
) -> Result<bool, DesignError> {
    use rayon::prelude::*;
    use std::sync::atomic::Ordering;
    let n_x = 2 * mech.points.len();
    if n_x == 0 || !designs.len().is_multiple_of(n_x) {
        return Err(DesignError {
            design: 0,
            message: format!(
                "{} coordinates is not a whole number of designs of {n_x}",
                designs.len()
            ),
        });
    }
    for (d, x0) in designs.chunks_exact(n_x).enumerate() {
        check_design(mech, x0).map_err(|message| DesignError { design: d, message })?;
    }
    let nd = designs.len() / n_x;
    let n = phis.len();
    assert_eq!(x.len(), nd * n * n_x, "x holds every design's poses");
    assert_eq!(
        assembled.len(),
        nd * n,
        "assembled holds every design's inputs"
    );
    if n == 0 {
        return Ok(!interrupt.load(Ordering::Relaxed));
    }
    x.par_chunks_mut(n * n_x)
        .zip(assembled.par_chunks_mut(n))
        .zip(designs.par_chunks_exact(n_x))
        .for_each_init(
            || Sweeper::new(mech),
            |sweeper, ((x, assembled), x0)| {
                if interrupt.load(Ordering::Relaxed) {
                    return;
                }
                sweeper.set_design(x0);
                sweeper.run_positions(phis, x, assembled);
            },
        );
    Ok(!interrupt.load(Ordering::Relaxed))
}

/// Whether `x0` is a design of `mech`'s topology that can be swept: finite coordinates within
/// 1e50, each body's points apart by more than 1e-12 of the design's span; the error says
/// which coordinate or points.
pub fn check_design(mech: &Mechanism, x0: &[f64]) -> Result<(), String> {
    if x0.len() != 2 * mech.points.len() {
        return Err(format!(
            "{} coordinates for {} points",
            x0.len(),
            mech.points.len()
        ));
    }
    if let Some(i) = x0.iter().position(|v| !v.is_finite() || v.abs() > 1e50) {
        return Err(format!(
            "{}.{} = {} is not a finite coordinate within 1e50",
            mech.points[i / 2].name,
            ["x", "y"][i % 2],
            x0[i]
        ));
    }
    let span = crate::kinematics::mechanism::length_scale(x0);
    for body in &mech.bodies {
        for (a, &p) in body.points.iter().enumerate() {
            for &q in &body.points[a + 1..] {
                if (point(x0, p) - point(x0, q)).norm() <= 1e-12 * span {
                    return Err(format!(
                        "points \"{}\" and \"{}\" of body \"{}\" coincide",
                        mech.points[p].name, mech.points[q].name, body.name
                    ));
                }
            }
        }
    }
    // A sliding pair's point on its guide's line (the initial pose must be assembled).
    for (k, s) in mech.slides.iter().enumerate() {
        let (a, b) = (point(x0, s.on.0), point(x0, s.on.1));
        let e = b - a;
        let name = |p: usize| &mech.points[p].name;
        if e.norm() <= 1e-12 * span {
            return Err(format!(
                "the guide points \"{}\" and \"{}\" of slide {} coincide",
                name(s.on.0),
                name(s.on.1),
                k + 1
            ));
        }
        let (_, off) = crate::numeric::planar::along_and_off(point(x0, s.point), a, b);
        if off.abs() > 1e-9 * span {
            return Err(format!(
                "\"{}\" is {} off the line through \"{}\" and \"{}\" (slide {})",
                name(s.point),
                crate::error::number(crate::error::significant(off.abs(), 6)),
                name(s.on.0),
                name(s.on.1),
                k + 1
            ));
        }
    }
    Ok(())
}
