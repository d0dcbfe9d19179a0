//! Input sweeps by continuation on the branch (assembly mode) of the initial configuration.
//!
//! A sweep starts at phi = 0 from the initial configuration and walks in both directions. Each
//! internal step predicts with the tangent x(phi + h) ~ x + h xdot (xdot from the velocity
//! analysis, which the instant centres need anyway) and corrects with Newton. A step is accepted
//! only when the corrector converges quickly and contracts from the predicted pose, and the
//! correction is small against the predicted motion; otherwise the step is halved. So the sweep
//! never jumps to another assembly mode, whatever spacing the user asks for, and it cannot step
//! over a narrow band of inputs where the design does not assemble. When the step falls below
//! `min_step` the branch has ended (a limit position): the remaining inputs in that direction are
//! reported as not assembled, with the residual 1/2 |Phi|^2 of the closest configuration that
//! Levenberg-Marquardt finds, itself continued input by input from the branch end.
//!
//! Where the topology has a closed-form plan (closed-form dyads) a step is first tried in closed
//! form (away from limit positions, with the same limit on the motion per step); without a loop
//! closure every input is evaluated up front and the poses are accepted in order under the same
//! conditions (`Sweeper::batch_closed_form`); with one, the plan's virtual input is predicted
//! by a septic Hermite polynomial through the last four poses, and where one plan's dyad aligns
//! another plan is tried before the general solver. Where the closed form stops near a limit
//! position, the plan locates the limit itself (a dyad's tangency by regula falsi on its
//! margin, a loop closure's fold along its virtual input), and the branch ends there without
//! the failed corrector runs and the extended-system solve ([`FoldSolver`]) that the general
//! solver needs; where it finds none, the general solver goes on.

use std::ops::ControlFlow;

use crate::kinematics::constraints::{ConstraintSet, InputKind};
use crate::kinematics::dyads::DyadPlan;
use crate::kinematics::fold::FoldSolver;
use crate::kinematics::mechanism::{length_scale, Mechanism};
use crate::kinematics::passengers::Passengers;
use crate::kinematics::position::{LmStart, PositionSolver, SolverSettings};
use crate::numeric::lanes::{F64s, LANES, V2};
use crate::numeric::lu::{lu_solve_transpose, Singular};
use crate::numeric::planar::{
    finish_lanes, hermite_extrapolate, lane_max, max_abs, max_abs_diff, null_direction,
};

/// Closed-form steps are taken only where every dyad's height is at least this share of its
/// shorter side: nearer a limit position the predictor-corrector locates the limit.
pub const CLOSED_FORM_MARGIN: f64 = 0.02;

/// Step control of the continuation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepSettings {
    /// Largest internal input step, radians (for a length input, times the design's length
    /// scale).
    pub max_step: f64,
    /// Smallest internal step before the branch is declared ended, radians (likewise).
    pub min_step: f64,
    /// Largest predicted point displacement per step, relative to the length scale.
    pub max_displacement: f64,
    /// Newton iterations allowed for a corrector.
    pub corrector_iterations: usize,
    /// Largest input step of the closest-configuration continuation beyond a branch end
    /// (likewise).
    pub closest_step: f64,
    /// Levenberg-Marquardt iterations allowed for each closest configuration.
    pub closest_iterations: usize,
    /// Whether a plan without loop closure evaluates every input up front
    /// (`Sweeper::batch_closed_form`; the same result as step by step, faster).
    pub batch_closed_form: bool,
}

impl Default for SweepSettings {
    fn default() -> Self {
        SweepSettings {
            max_step: 2f64.to_radians(),
            min_step: 1e-8,
            max_displacement: 0.05,
            corrector_iterations: 6,
            closest_step: 10f64.to_radians(),
            closest_iterations: 30,
            batch_closed_form: true,
        }
    }
}

/// The result of a sweep, one entry per requested input, in the order requested.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Sweep {
    /// Number of coordinates per pose (2 per point).
    pub n_x: usize,
    /// Input values, radians.
    pub phi: Vec<f64>,
    /// Poses, `n_x` coordinates each (closest configurations where not assembled).
    pub x: Vec<f64>,
    /// Velocities per unit input, `n_x` each (zero where not available).
    pub xdot: Vec<f64>,
    /// 1/2 |Phi|^2 at each pose where not assembled (0 where assembled: the pose satisfies the
    /// constraints to the solver's tolerance; [`crate::analysis::analyze`] reports the value).
    pub residual: Vec<f64>,
    /// Whether the pose lies on the branch of the initial configuration.
    pub assembled: Vec<bool>,
    /// Whether `xdot` holds a velocity (assembled and Phi_q regular).
    pub has_velocity: Vec<bool>,
}

impl Sweep {
    /// Pose of entry `k`.
    pub fn pose(&self, k: usize) -> &[f64] {
        &self.x[k * self.n_x..(k + 1) * self.n_x]
    }

    /// Velocity of entry `k`.
    pub fn velocity(&self, k: usize) -> &[f64] {
        &self.xdot[k * self.n_x..(k + 1) * self.n_x]
    }

    /// Number of entries.
    pub fn len(&self) -> usize {
        self.phi.len()
    }

    /// Whether there are no entries.
    pub fn is_empty(&self) -> bool {
        self.phi.is_empty()
    }

    /// Sizes the buffers for `phis` (every entry is then written by the sweep: no clearing).
    fn reset(&mut self, n_x: usize, phis: &[f64]) {
        let n = phis.len();
        self.n_x = n_x;
        self.phi.clear();
        self.phi.extend_from_slice(phis);
        self.x.resize(n * n_x, 0.0);
        self.xdot.resize(n * n_x, 0.0);
        self.residual.resize(n, 0.0);
        self.assembled.resize(n, false);
        self.has_velocity.resize(n, false);
    }
}

/// One input of a streamed sweep ([`Sweeper::run_streamed`]), in the whole mechanism's
/// coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepRow<'a> {
    /// Index of the input in the inputs given.
    pub k: usize,
    /// The input, radians.
    pub phi: f64,
    /// The pose reached (the closest configuration where not assembled).
    pub x: &'a [f64],
    /// Its velocity per unit input (None where not assembled or Phi_q is singular).
    pub xdot: Option<&'a [f64]>,
    /// 1/2 |Phi|^2 where not assembled (0 where assembled, as in [`Sweep::residual`]).
    pub residual: f64,
    /// Whether the pose lies on the branch of the initial configuration.
    pub assembled: bool,
}

/// Where a walk puts what it reached at each input (a row of the core's coordinates).
trait WalkOut {
    /// The row of one input.
    fn put(&mut self, row: SweepRow) -> ControlFlow<()>;

    /// The rows the batch closed form writes into up front, if this output holds them.
    fn rows(&mut self) -> Option<&mut Sweep> {
        None
    }
}

impl WalkOut for Sweep {
    fn put(&mut self, r: SweepRow) -> ControlFlow<()> {
        let k = r.k;
        let row = k * self.n_x..(k + 1) * self.n_x;
        self.x[row.clone()].copy_from_slice(r.x);
        match r.xdot {
            Some(v) => self.xdot[row].copy_from_slice(v),
            None => self.xdot[row].fill(0.0),
        }
        self.residual[k] = r.residual;
        self.assembled[k] = r.assembled;
        self.has_velocity[k] = r.xdot.is_some();
        ControlFlow::Continue(())
    }

    fn rows(&mut self) -> Option<&mut Sweep> {
        Some(self)
    }
}

/// The output of [`Sweeper::run_streamed`]: each core row expanded to the whole mechanism and
/// handed on.
struct StreamOut<'a, F> {
    passengers: Option<&'a Passengers>,
    x: Vec<f64>,
    xdot: Vec<f64>,
    row: F,
}

impl<F: FnMut(SweepRow) -> ControlFlow<()>> WalkOut for StreamOut<'_, F> {
    fn put(&mut self, r: SweepRow) -> ControlFlow<()> {
        let Some(p) = self.passengers else {
            return (self.row)(r);
        };
        p.expand(r.x, &mut self.x);
        let xdot = r.xdot.map(|v| {
            p.expand(v, &mut self.xdot);
            &self.xdot[..]
        });
        (self.row)(SweepRow {
            x: &self.x,
            xdot,
            ..r
        })
    }
}

/// The mechanism's coordinate of core coordinate c.
#[inline]
fn full_index(passengers: &Option<Passengers>, c: usize) -> usize {
    match passengers {
        Some(p) => 2 * p.core_points[c / 2] + c % 2,
        None => c,
    }
}

/// Sweeps one mechanism design after another on reusable buffers (no allocation per sweep once
/// the buffers have grown to the number of inputs).
///
/// The equations solved are those of the mechanism without its passenger points (see
/// [`crate::kinematics::passengers`]); the sweeps it writes, and every method taking a pose,
/// use the coordinates of the whole mechanism.
#[derive(Debug, Clone)]
pub struct Sweeper {
    /// The constraint equations solved: the mechanism's, without its passenger points.
    pub cs: ConstraintSet,
    /// The position solver (its workspace reused from input to input).
    pub solver: PositionSolver,
    /// Continuation settings.
    pub settings: SweepSettings,
    /// The passenger points, placed after each pose of the core (None: there are none).
    passengers: Option<Passengers>,
    /// The mechanism's own equations where it has passengers (for its residual).
    full: Option<ConstraintSet>,
    /// Initial coordinates of the current design: the core's (those of `cs`), and the whole
    /// mechanism's.
    x0: Vec<f64>,
    full_x0: Vec<f64>,
    /// The sweep of the core, where there are passengers.
    core_sweep: Sweep,
    /// Workspace of the sensitivities.
    sens: Sensitivity,
    n_x: usize,
    xc: Vec<f64>,
    xdot_c: Vec<f64>,
    xp: Vec<f64>,
    xdot_p: Vec<f64>,
    /// The limit position ahead on the current walk.
    folds: FoldTracking,
    /// The continuation of the closest configuration where the design does not assemble.
    closest: ClosestContinuation,
    /// The pose and velocity off a singular start (see [`Sweeper::leave_singular`]).
    singular: SingularStart,
    /// The parameter of a closed-form loop closure and its history.
    closure: ClosureHistory,
    /// The inputs of the last sweep and the batch evaluation's blocks.
    batch: Batch,
    /// The fixed points (the closed form writes the moving ones only).
    fixed_points: Vec<usize>,
    /// Closed-form plans of the topology (the fast path; none: the general solver only).
    /// With a loop closure there may be several; `active` is the one in use.
    dyads: Vec<DyadPlan>,
    active: usize,
    /// Statistics of the last sweep.
    stats: SweepStats,
}

/// How the last sweep went: internal steps taken, of them in closed form, and rejected.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SweepStats {
    /// Internal steps of the last sweep.
    pub steps: usize,
    /// Steps solved in closed form.
    pub closed_form_steps: usize,
    /// Steps rejected (a closed-form step that failed its check).
    pub rejected: usize,
}

/// Workspace of the sensitivities: a core pose, its gradient, its rate, the adjoint and the
/// Jacobians in x0 and phi, and the residual of the whole mechanism.
#[derive(Debug, Clone)]
struct Sensitivity {
    core_x: Vec<f64>,
    core_g: Vec<f64>,
    core_v: Vec<f64>,
    core_a: Vec<f64>,
    gq: Vec<f64>,
    jz: Vec<f64>,
    jphi: Vec<f64>,
    res: Vec<f64>,
}

/// The limit position ahead on the current walk (see [`Sweeper::locate_fold`]), its pose, the
/// attempts made to find it, the tangent it starts from and the solver.
#[derive(Debug, Clone)]
struct FoldTracking {
    ahead: Option<f64>,
    x: Vec<f64>,
    attempts: u8,
    /// Whether the last closed-form step failed in the active plan near a limit position (its
    /// margin below [`CLOSED_FORM_MARGIN`], or no solution).
    near_limit: bool,
    v: Vec<f64>,
    solver: FoldSolver,
}

/// The closest configuration followed where the design does not assemble.
#[derive(Debug, Clone)]
struct ClosestContinuation {
    /// The damping of the last closest configuration of this walk.
    lambda: Option<f64>,
    /// The input of the closest configuration before the last one (its pose in `x_prev`) and
    /// the secant prediction from the two.
    prev: Option<f64>,
    x_prev: Vec<f64>,
    x_pred: Vec<f64>,
}

/// The pose and velocity off a singular start.
#[derive(Debug, Clone)]
struct SingularStart {
    x: Vec<f64>,
    xdot: Vec<f64>,
}

/// A closed-form loop closure's parameter theta at the current pose, its rate, d x / d theta,
/// and theta with its rate at the previous three poses and the input steps from there (the
/// Hermite predictor; None at the start of a walk or of a plan).
#[derive(Debug, Clone)]
struct ClosureHistory {
    xt: Vec<f64>,
    theta: f64,
    rate: f64,
    history: [Option<(f64, f64, f64)>; 3],
}

/// The inputs of the last sweep, their ascending order and their (sin, cos); the squared dyad
/// margin of every input's closed-form pose (negative where a dyad cannot close) for the batch
/// evaluation of a plan without loop closure; a block of `LANES` poses and velocities, per
/// point.
#[derive(Debug, Clone, Default)]
struct Batch {
    inputs: Vec<f64>,
    order: Vec<usize>,
    sin_cos: Vec<(f64, f64)>,
    margin2: Vec<f64>,
    /// With `positions_only`, the largest velocity entry of every input's pose (max_abs of
    /// its row, which is then not written).
    vmax: Vec<f64>,
    /// Whether the sweep writes positions only ([`Sweeper::run_positions`]): the batch then
    /// keeps each row's largest velocity instead of the velocities.
    positions_only: bool,
    block_x: Vec<V2<F64s>>,
    block_v: Vec<V2<F64s>>,
}

impl Sweeper {
    /// The unit of the input steps in [`SweepSettings`]: 1 for an angle input (radians), the
    /// design's length scale for a length input (a step of 2 degrees is one of 3.5 % of it).
    #[inline]
    fn input_unit(&self) -> f64 {
        match self.cs.input {
            InputKind::Angle => 1.0,
            InputKind::Length => self.solver.length,
        }
    }

    /// The largest input step, in the input's unit.
    #[inline]
    fn max_step(&self) -> f64 {
        self.settings.max_step * self.input_unit()
    }

    /// The smallest input step, in the input's unit.
    #[inline]
    fn min_step(&self) -> f64 {
        self.settings.min_step * self.input_unit()
    }

    /// The largest step of the closest-configuration continuation, in the input's unit.
    #[inline]
    fn closest_step(&self) -> f64 {
        self.settings.closest_step * self.input_unit()
    }

    /// A sweeper for the mechanism as written in its problem file.
    pub fn new(mech: &Mechanism) -> Sweeper {
        let passengers = Passengers::of(mech);
        let core = passengers.as_ref().map_or(mech, |p| &p.core);
        let cs = ConstraintSet::new(core);
        let full = passengers.as_ref().map(|_| ConstraintSet::new(mech));
        let x0 = core.initial_coordinates();
        // Tolerances are relative to the whole mechanism's span.
        let solver = PositionSolver::new(&cs, mech.length_scale(), SolverSettings::default());
        let n_x = cs.n_x;
        let (n_q, full_rows) = (cs.n_q, full.as_ref().map_or(0, |f| f.n_rows));
        let dyads = DyadPlan::alternatives(&cs, &x0);
        let fixed_points = (0..cs.fixed.len()).filter(|&p| cs.fixed[p]).collect();
        let fold_solver = FoldSolver::new(&cs);
        let zeros = || vec![0.0; n_x];
        Sweeper {
            dyads,
            active: 0,
            cs,
            solver,
            settings: SweepSettings::default(),
            passengers,
            full,
            full_x0: mech.initial_coordinates(),
            x0,
            core_sweep: Sweep::default(),
            sens: Sensitivity {
                core_x: zeros(),
                core_g: zeros(),
                core_v: zeros(),
                core_a: zeros(),
                gq: vec![0.0; n_q],
                jz: vec![0.0; n_q * n_x],
                jphi: vec![0.0; n_q],
                res: vec![0.0; full_rows.max(n_q)],
            },
            n_x,
            xc: zeros(),
            xdot_c: zeros(),
            xp: zeros(),
            xdot_p: zeros(),
            folds: FoldTracking {
                ahead: None,
                x: zeros(),
                attempts: 0,
                near_limit: false,
                v: zeros(),
                solver: fold_solver,
            },
            closest: ClosestContinuation {
                lambda: None,
                prev: None,
                x_prev: zeros(),
                x_pred: zeros(),
            },
            singular: SingularStart {
                x: zeros(),
                xdot: zeros(),
            },
            closure: ClosureHistory {
                xt: zeros(),
                theta: 0.0,
                rate: 0.0,
                history: [None; 3],
            },
            batch: Batch::default(),
            fixed_points,
            stats: SweepStats::default(),
        }
    }

    /// Replaces the initial coordinates (a new design of the same topology; the mechanism's
    /// coordinates).
    pub fn set_design(&mut self, x0: &[f64]) {
        self.full_x0.copy_from_slice(x0);
        match &mut self.passengers {
            Some(p) => {
                p.set_design(x0);
                p.gather(x0, &mut self.x0);
            }
            None => self.x0.copy_from_slice(x0),
        }
        self.solver.length = length_scale(x0);
        for d in self.dyads.iter_mut() {
            d.set_initial_pose(&self.x0);
        }
    }

    /// How the last sweep went.
    pub fn stats(&self) -> SweepStats {
        self.stats
    }

    /// The closed-form plans of the topology (empty: the general solver only).
    pub fn closed_form_plans(&self) -> &[DyadPlan] {
        &self.dyads
    }

    /// Solves every pose with the general solver, never in closed form (a reference for the
    /// closed form, or a way around it).
    pub fn without_closed_form(&mut self) {
        self.dyads.clear();
        self.active = 0;
    }

    /// The initial coordinates of the current design (the mechanism's).
    pub fn initial_coordinates(&self) -> &[f64] {
        &self.full_x0
    }

    /// Sweeps the inputs `phis` (radians, any order) and writes the result into `out`.
    pub fn run(&mut self, phis: &[f64], out: &mut Sweep) {
        let Some(p) = self.passengers.take() else {
            self.run_core(phis, out);
            return;
        };
        let mut core = std::mem::take(&mut self.core_sweep);
        self.run_core(phis, &mut core);
        let n_x = self.full_x0.len();
        out.reset(n_x, phis);
        let nc = core.n_x;
        for k in 0..core.len() {
            let row = k * n_x..(k + 1) * n_x;
            p.expand(&core.x[k * nc..(k + 1) * nc], &mut out.x[row.clone()]);
            p.expand(&core.xdot[k * nc..(k + 1) * nc], &mut out.xdot[row]);
        }
        out.residual.copy_from_slice(&core.residual);
        out.assembled.copy_from_slice(&core.assembled);
        out.has_velocity.copy_from_slice(&core.has_velocity);
        self.core_sweep = core;
        self.passengers = Some(p);
    }

    /// The poses of [`Sweeper::run`] (the mechanism's coordinates, `n_x` per input) into `x`
    /// and whether each is assembled into `assembled`, without the velocities: what a batch of
    /// designs needs ([`crate::analysis::paths`]). The same poses, bit for bit.
    pub fn run_positions(&mut self, phis: &[f64], x: &mut [f64], assembled: &mut [bool]) {
        let mut core = std::mem::take(&mut self.core_sweep);
        self.batch.positions_only = true;
        self.run_core(phis, &mut core);
        self.batch.positions_only = false;
        let n_x = self.full_x0.len();
        match &self.passengers {
            Some(p) => {
                let nc = core.n_x;
                for (k, row) in x.chunks_exact_mut(n_x).enumerate() {
                    p.expand(&core.x[k * nc..(k + 1) * nc], row);
                }
            }
            None => x.copy_from_slice(&core.x),
        }
        assembled.copy_from_slice(&core.assembled);
        self.core_sweep = core;
    }

    /// Sweeps the inputs `phis` (radians) as [`Sweeper::run`] does, but hands each input's
    /// result to `row` as the sweep reaches it instead of storing it, so a sweep of any length
    /// runs in constant memory (beyond the inputs themselves when they are not in ascending
    /// order). Each walk starts from the initial pose: first the inputs below 0 in decreasing
    /// order, then those at or above 0 in increasing order. The poses are those of
    /// [`Sweeper::run`] (step by step, without its batch evaluation, which gives the same
    /// poses). Stops, returning Break, when `row` does.
    pub fn run_streamed(
        &mut self,
        phis: &[f64],
        row: impl FnMut(SweepRow) -> ControlFlow<()>,
    ) -> ControlFlow<()> {
        self.stats.steps = 0;
        self.stats.closed_form_steps = 0;
        self.stats.rejected = 0;
        let passengers = self.passengers.take();
        let n = self.full_x0.len();
        let mut out = StreamOut {
            passengers: passengers.as_ref(),
            x: vec![0.0; n],
            xdot: vec![0.0; n],
            row,
        };
        let flow = if phis.is_sorted_by(|a, b| a.total_cmp(b).is_le()) {
            // The order is the inputs' own: no index, the (sin, cos) computed as reached.
            self.batch.inputs.clear();
            self.batch.order.clear();
            self.batch.sin_cos.clear();
            let split = phis.partition_point(|&p| p < 0.0);
            self.walk_down_up((0..split).rev(), split..phis.len(), phis, &mut out)
        } else {
            self.prepare_inputs(phis);
            let order = std::mem::take(&mut self.batch.order);
            let split = order.partition_point(|&k| phis[k] < 0.0);
            let (down, up) = order.split_at(split);
            let flow = self.walk_down_up(
                down.iter().rev().copied(),
                up.iter().copied(),
                phis,
                &mut out,
            );
            self.batch.order = order;
            flow
        };
        self.passengers = passengers;
        flow
    }

    /// The two walks of [`Sweeper::run_streamed`], the second unless the first was stopped.
    fn walk_down_up(
        &mut self,
        down: impl Iterator<Item = usize>,
        up: impl Iterator<Item = usize>,
        phis: &[f64],
        out: &mut impl WalkOut,
    ) -> ControlFlow<()> {
        self.walk(down, phis, out, false)?;
        self.walk(up, phis, out, false)
    }

    /// The core's coordinates of the mechanism's `x`, into `core_x`.
    fn gather_core(&mut self, x: &[f64]) {
        match &self.passengers {
            Some(p) => p.gather(x, &mut self.sens.core_x),
            None => self.sens.core_x.copy_from_slice(x),
        }
    }

    /// 1/2 |Phi|^2 of the mechanism (passengers included) at its pose `x` and input `phi`.
    pub fn residual_value(&mut self, x: &[f64], phi: f64) -> f64 {
        self.residual_value_sc(x, self.cs.input.pair(phi))
    }

    /// [`Sweeper::residual_value`] at input k of the last sweep, `phi`: its (sin, cos) kept
    /// from the sweep where the sweep kept them (the same bits as computing them again).
    pub fn residual_value_of_input(&mut self, x: &[f64], k: usize, phi: f64) -> f64 {
        let kept = self
            .batch
            .inputs
            .get(k)
            .is_some_and(|p| p.to_bits() == phi.to_bits());
        let sc = match self.batch.sin_cos.get(k) {
            Some(&sc) if kept => sc,
            _ => self.cs.input.pair(phi),
        };
        self.residual_value_sc(x, sc)
    }

    /// [`Sweeper::residual_value`] of every pose of `poses` (the mechanism's coordinates,
    /// one row per input of `phis`) into `out`, four poses at a time: the same bits as one by
    /// one, the inputs' (sin, cos) kept from the last sweep where it swept these inputs.
    pub fn residual_values(&mut self, poses: &[f64], phis: &[f64], out: &mut [f64]) {
        let n = phis.len();
        let n_x = self.full_x0.len();
        assert_eq!(poses.len(), n * n_x, "one pose per input");
        assert_eq!(out.len(), n, "one value per input");
        let kept = self.holds_inputs(phis);
        let sc = |k: usize| match self.batch.sin_cos.get(k) {
            Some(&sc) if kept => sc,
            _ => self.cs.input.pair(phis[k]),
        };
        let (cs, x0) = match &self.full {
            Some(full) => (full, &self.full_x0),
            None => (&self.cs, &self.x0),
        };
        for start in (0..n).step_by(LANES) {
            // The last block repeats its last pose in the lanes beyond the end.
            let k = |l: usize| (start + l).min(n - 1);
            let rows: [&[f64]; LANES] =
                std::array::from_fn(|l| &poses[k(l) * n_x..(k(l) + 1) * n_x]);
            let values = cs.residual_values_lanes(&rows, x0, std::array::from_fn(|l| sc(k(l))));
            let lanes = LANES.min(n - start);
            out[start..start + lanes].copy_from_slice(&values[..lanes]);
        }
    }

    fn residual_value_sc(&mut self, x: &[f64], sc: (f64, f64)) -> f64 {
        let (cs, x0) = match &self.full {
            Some(full) => (full, &self.full_x0),
            None => (&self.cs, &self.x0),
        };
        let r = &mut self.sens.res[..cs.n_rows];
        cs.residual_sc(x, x0, sc, r);
        0.5 * r.iter().map(|v| v * v).sum::<f64>()
    }

    /// Accelerations per unit input (d^2 x / d phi^2, the mechanism's coordinates) at an
    /// assembled pose `x` with velocities `xdot` (see [`PositionSolver::acceleration`]).
    pub fn acceleration(
        &mut self,
        x: &[f64],
        phi: f64,
        xdot: &[f64],
        xddot: &mut [f64],
    ) -> Result<(), Singular> {
        let Some(p) = &self.passengers else {
            return self
                .solver
                .acceleration(&self.cs, x, &self.x0, phi, xdot, xddot);
        };
        p.gather(x, &mut self.sens.core_x);
        p.gather(xdot, &mut self.sens.core_v);
        self.solver.acceleration(
            &self.cs,
            &self.sens.core_x,
            &self.x0,
            phi,
            &self.sens.core_v,
            &mut self.sens.core_a,
        )?;
        p.expand(&self.sens.core_a, xddot);
        Ok(())
    }

    /// Total derivative of a pose term T(x) at the assembled pose `x` (input `phi`) with
    /// respect to the design: given dT/dx in `gx` (the mechanism's coordinates; consumed),
    /// adds dT/dx0 into `dx0` and returns dT/dphi. With the adjoint lambda of
    /// Phi_q^T lambda = dT/dq, dT/dx0 = (dT/dx)_fixed - Phi_x0^T lambda and
    /// dT/dphi = -lambda^T Phi_phi (passengers pulled back onto the core first). None (and
    /// nothing added) where Phi_q is singular (a set of measure zero).
    pub fn pose_gradient(
        &mut self,
        x: &[f64],
        phi: f64,
        gx: &mut [f64],
        dx0: &mut [f64],
    ) -> Option<f64> {
        self.gather_core(x);
        self.solver
            .velocity(
                &self.cs,
                &self.sens.core_x,
                &self.x0,
                phi,
                &mut self.sens.core_v,
            )
            .ok()?;
        match &self.passengers {
            Some(p) => {
                p.pull_back(x, gx, dx0);
                p.gather(gx, &mut self.sens.core_g);
            }
            None => self.sens.core_g.copy_from_slice(gx),
        }
        let cs = &self.cs;
        let (lu, piv) = self.solver.factors().expect("factored by velocity");
        cs.gather_q(&self.sens.core_g, &mut self.sens.gq);
        let (nq, nx) = (cs.n_q, cs.n_x);
        lu_solve_transpose(lu, nq, piv, &mut self.sens.gq);
        cs.jacobian_x0(&self.sens.core_x, &self.x0, phi, &mut self.sens.jz);
        cs.jacobian_phi(&self.sens.core_x, &self.x0, phi, &mut self.sens.jphi);
        for c in 0..nx {
            let mut s = if cs.fixed[c / 2] {
                self.sens.core_g[c]
            } else {
                0.0
            };
            for r in 0..nq {
                s -= self.sens.jz[r * nx + c] * self.sens.gq[r];
            }
            dx0[full_index(&self.passengers, c)] += s;
        }
        Some(
            -(0..nq)
                .map(|r| self.sens.jphi[r] * self.sens.gq[r])
                .sum::<f64>(),
        )
    }

    /// Derivative of `scale * 1/2 |Phi|^2` at a closest configuration `x` (input `phi`) with
    /// respect to the design at fixed x (the configuration minimises it, so this is the total
    /// derivative where it converged): adds `scale * Phi_x0^T Phi` into `dx0` and returns
    /// `scale * Phi_phi^T Phi`. The passengers' rows vanish and contribute nothing.
    pub fn residual_gradient(&mut self, x: &[f64], phi: f64, scale: f64, dx0: &mut [f64]) -> f64 {
        self.gather_core(x);
        let cs = &self.cs;
        let (nq, nx) = (cs.n_q, cs.n_x);
        let res = &mut self.sens.res[..cs.n_rows];
        cs.residual(&self.sens.core_x, &self.x0, phi, res);
        cs.jacobian_x0(&self.sens.core_x, &self.x0, phi, &mut self.sens.jz);
        cs.jacobian_phi(&self.sens.core_x, &self.x0, phi, &mut self.sens.jphi);
        for c in 0..nx {
            let s: f64 = (0..nq).map(|r| self.sens.jz[r * nx + c] * res[r]).sum();
            dx0[full_index(&self.passengers, c)] += scale * s;
        }
        scale * (0..nq).map(|r| self.sens.jphi[r] * res[r]).sum::<f64>()
    }

    /// [`Sweeper::run`] on the core.
    fn run_core(&mut self, phis: &[f64], out: &mut Sweep) {
        out.reset(self.n_x, phis);
        self.stats.steps = 0;
        self.stats.closed_form_steps = 0;
        self.stats.rejected = 0;
        self.prepare_inputs(phis);
        let order = std::mem::take(&mut self.batch.order);
        let split = order.partition_point(|&k| phis[k] < 0.0);
        let batch = self.batch_closed_form(out);
        // Upwards from phi = 0, then downwards.
        let _ = self.walk(order[split..].iter().copied(), phis, out, batch);
        let _ = self.walk(order[..split].iter().rev().copied(), phis, out, batch);
        self.batch.order = order;
    }

    /// Whether the inputs kept by [`Sweeper::prepare_inputs`] are `phis`, bit for bit.
    fn holds_inputs(&self, phis: &[f64]) -> bool {
        self.batch.inputs.len() == phis.len()
            && self
                .batch
                .inputs
                .iter()
                .zip(phis)
                .all(|(a, b)| a.to_bits() == b.to_bits())
    }

    /// The inputs' ascending order and (sin, cos). Synthesis sweeps the same inputs for every
    /// design: both are kept from the last sweep when the inputs are the same.
    fn prepare_inputs(&mut self, phis: &[f64]) {
        if !self.holds_inputs(phis) {
            self.batch.inputs.clear();
            self.batch.inputs.extend_from_slice(phis);
            self.batch.order.clear();
            self.batch.order.extend(0..phis.len());
            self.batch
                .order
                .sort_by(|&a, &b| phis[a].total_cmp(&phis[b]));
            self.batch.sin_cos.clear();
            let input = self.cs.input;
            self.batch
                .sin_cos
                .extend(phis.iter().map(|&p| input.pair(p)));
        }
    }

    /// (sin, cos) of input k: kept by [`Sweeper::prepare_inputs`], or computed here.
    #[inline]
    fn input_sc(&self, phis: &[f64], k: usize) -> (f64, f64) {
        match self.batch.sin_cos.get(k) {
            Some(&sc) => sc,
            None => self.cs.input.pair(phis[k]),
        }
    }

    /// Without a loop closure the closed-form pose at an input does not depend on the path
    /// that reached it, only on the dyad sides (read from the initial pose when a walk
    /// starts): every input's pose and velocity is then written into `out` up front, in one
    /// loop whose iterations are independent (so they overlap in the processor), and
    /// [`Sweeper::walk`] accepts them in order under exactly the conditions of a sequential
    /// closed-form step, handing over to the sequential path at the first one that fails.
    /// False when the plan has a closure (or there is none).
    fn batch_closed_form(&mut self, out: &mut Sweep) -> bool {
        let Some(plan) = self.dyads.first_mut() else {
            return false;
        };
        if plan.has_closure() || !self.settings.batch_closed_form {
            return false;
        }
        plan.read_sides(&self.x0);
        let plan = &self.dyads[0];
        let n_x = self.n_x;
        let n = self.batch.sin_cos.len();
        self.batch.margin2.resize(n, 0.0);
        let positions_only = self.batch.positions_only;
        if positions_only {
            self.batch.vmax.resize(n, 0.0);
        }
        // A block of LANES poses, one V2 of lanes per point; the fixed points at x0, at rest
        // (the closed form writes the moving points only).
        let zero = V2::splat([0.0, 0.0]);
        self.batch.block_x.clear();
        self.batch.block_x.resize(n_x / 2, zero);
        self.batch.block_v.clear();
        self.batch.block_v.resize(n_x / 2, zero);
        for &p in &self.fixed_points {
            self.batch.block_x[p] = V2::splat([self.x0[2 * p], self.x0[2 * p + 1]]);
        }
        for start in (0..n).step_by(LANES) {
            // The last block repeats its last input in the lanes beyond the end.
            let sc = |l: usize| self.batch.sin_cos[(start + l).min(n - 1)];
            let sin = F64s(std::array::from_fn(|l| sc(l).0));
            let cos = F64s(std::array::from_fn(|l| sc(l).1));
            let m2 = plan.pass_lanes((sin, cos), &mut self.batch.block_x, &mut self.batch.block_v);
            for l in 0..LANES.min(n - start) {
                let k = start + l;
                self.batch.margin2[k] = m2.0[l];
                if positions_only {
                    let rows = out.x[k * n_x..(k + 1) * n_x].as_chunks_mut::<2>().0;
                    // max_abs of the row: the fixed points' zeros change nothing.
                    let mut m = [0.0f64; 2];
                    for (x, (bx, bv)) in rows
                        .iter_mut()
                        .zip(self.batch.block_x.iter().zip(&self.batch.block_v))
                    {
                        *x = [bx.x.0[l], bx.y.0[l]];
                        lane_max(&mut m, [bv.x.0[l].abs(), bv.y.0[l].abs()]);
                    }
                    self.batch.vmax[k] = finish_lanes(m, None);
                    continue;
                }
                let rows = out.x[k * n_x..(k + 1) * n_x]
                    .as_chunks_mut::<2>()
                    .0
                    .iter_mut()
                    .zip(out.xdot[k * n_x..(k + 1) * n_x].as_chunks_mut::<2>().0);
                for ((x, v), (bx, bv)) in
                    rows.zip(self.batch.block_x.iter().zip(&self.batch.block_v))
                {
                    *x = [bx.x.0[l], bx.y.0[l]];
                    *v = [bv.x.0[l], bv.y.0[l]];
                }
            }
        }
        true
    }

    fn start(&mut self) -> bool {
        self.xc.copy_from_slice(&self.x0);
        // The closed form writes moving points only: fixed points at x0, at rest.
        self.xp.copy_from_slice(&self.x0);
        self.xdot_p.fill(0.0);
        self.closure.xt.fill(0.0);
        // Without a loop closure the velocity at phi = 0 is the closed form's where every dyad
        // has a height (Phi_q is then regular: block-triangular with the dyads' 2 x 2 blocks).
        let closed = match self.dyads.first_mut() {
            Some(plan) if !plan.has_closure() => {
                plan.read_sides(&self.x0);
                self.xdot_c.fill(0.0);
                plan.pass_margin2((0.0, 1.0), &mut self.xp, &mut self.xdot_c)
                    .is_some_and(|m2| m2 > 0.0)
            }
            _ => false,
        };
        self.closure.theta = 0.0;
        self.closure.rate = 0.0;
        self.active = 0;
        let regular = if closed {
            // No factors of Phi_q at this pose for the chord corrector; the sides are read and
            // there is no virtual input.
            self.solver.lu_valid = false;
            true
        } else {
            let regular = self
                .solver
                .velocity(&self.cs, &self.xc, &self.x0, 0.0, &mut self.xdot_c)
                .is_ok();
            self.update_closed_form(1.0);
            regular
        };
        self.closure.history = [None; 3];
        regular
    }

    /// The closed form's state (dyad sides, loop-closure parameter) read from the current
    /// pose, after a step of the general solver.
    fn update_closed_form(&mut self, step: f64) {
        let Some(d) = self.dyads.get_mut(self.active) else {
            return;
        };
        d.read_sides(&self.xc);
        if let Some((t, r)) = d.parameter(&self.xc, &self.xdot_c, self.closure.theta) {
            self.set_theta(t, r, step);
        }
    }

    /// The closed-form step from (phi_c, xc) to phi_n (sc its sin and cos): the active plan,
    /// then the others (each with its dyad sides and virtual input read from the current
    /// pose). It is taken away from limit positions only, and for a motion no larger than a
    /// continuation step would allow; true when the pose was accepted into (xc, xdot_c).
    fn closed_form_step(&mut self, phi_c: f64, phi_n: f64, sc: (f64, f64), l: f64) -> bool {
        let n = self.dyads.len();
        if n == 0 {
            return false;
        }
        let dphi = phi_n - phi_c;
        self.folds.near_limit = false;
        for attempt in 0..n {
            let p = if self.active + attempt < n {
                self.active + attempt
            } else {
                self.active + attempt - n
            };
            let (guess, switched) = if attempt == 0 {
                let guess = if self.dyads[p].has_closure() {
                    self.predict_theta(dphi)
                } else {
                    0.0
                };
                (guess, false)
            } else {
                let plan = &mut self.dyads[p];
                plan.read_sides(&self.xc);
                match plan.parameter(&self.xc, &self.xdot_c, 0.0) {
                    Some((t, r)) => (t + dphi * r, true),
                    None => continue,
                }
            };
            let Some(sol) = self.dyads[p].solve(
                &self.x0,
                sc,
                guess,
                l,
                &mut self.xp,
                &mut self.xdot_p,
                &mut self.closure.xt,
            ) else {
                self.folds.near_limit |= attempt == 0;
                continue;
            };
            let moved = max_abs_diff(&self.xp, &self.xc);
            if sol.margin < CLOSED_FORM_MARGIN {
                self.folds.near_limit |= attempt == 0;
                continue;
            }
            if moved > 2.0 * self.settings.max_displacement * l {
                continue;
            }
            std::mem::swap(&mut self.xc, &mut self.xp);
            std::mem::swap(&mut self.xdot_c, &mut self.xdot_p);
            self.set_theta(sol.theta, sol.theta_rate, dphi);
            if switched {
                // A fresh plan: its theta history starts here.
                self.active = p;
                self.closure.history = [None; 3];
            }
            self.solver.lu_valid = false;
            return true;
        }
        false
    }

    /// theta after an input step s: the Hermite polynomial through theta and its rate at the
    /// current pose and the previous three ([`hermite_extrapolate`]; error O(s^8)).
    fn predict_theta(&self, s: f64) -> f64 {
        hermite_extrapolate(
            (self.closure.theta, self.closure.rate),
            self.closure.history,
            s,
        )
    }

    /// Records theta and its rate at the current pose, reached by an input step `step`.
    fn set_theta(&mut self, theta: f64, rate: f64, step: f64) {
        self.closure.history = [
            Some((self.closure.theta, self.closure.rate, step)),
            self.closure.history[0],
            self.closure.history[1],
        ];
        self.closure.theta = theta;
        self.closure.rate = rate;
    }

    fn walk(
        &mut self,
        ks: impl Iterator<Item = usize>,
        phis: &[f64],
        out: &mut impl WalkOut,
        batch: bool,
    ) -> ControlFlow<()> {
        let mut regular = self.start();
        self.folds.ahead = None;
        self.folds.attempts = 0;
        self.closest.lambda = None;
        self.closest.prev = None;
        let mut phi_c = 0.0;
        let mut h = self.max_step();
        let mut on_branch = true;
        // Beyond the branch end, whether the last closest configuration assembled with a
        // regular Phi_q (and is followed by continuation), and that continuation's step.
        let mut off_regular = false;
        let mut h_off = self.max_step();
        let mut ks = ks.peekable();
        if batch && regular {
            if let Some(rows) = out.rows() {
                self.accept_batch(&mut ks, &mut phi_c, &mut h, phis, rows);
            }
        }
        for k in ks {
            let target = phis[k];
            if on_branch {
                let sc = self.input_sc(phis, k);
                on_branch = self.continue_to(&mut phi_c, &mut h, &mut regular, target, sc);
            }
            if on_branch {
                // Within the solver's tolerance (residual 0); `analysis` reports the exact value.
                out.put(SweepRow {
                    k,
                    phi: target,
                    x: &self.xc,
                    xdot: regular.then_some(&self.xdot_c[..]),
                    residual: 0.0,
                    assembled: true,
                })?;
            } else {
                // Beyond the branch end: the closest configuration, continued from the last one.
                // Where it assembles (the design assembles again beyond a gap, on this branch
                // or another), continuation follows that pose, input by input, until it ends
                // in turn: the same configurations Levenberg-Marquardt would find, for a
                // fraction of the work. Either way the input is not on the followed branch.
                let sc = self.input_sc(phis, k);
                let followed = off_regular
                    && self.continue_to(&mut phi_c, &mut h_off, &mut off_regular, target, sc);
                let residual = if followed {
                    self.solver
                        .residual_value(&self.cs, &self.xc, &self.x0, target)
                } else {
                    let (residual, assembled) = self.track_closest(&mut phi_c, target);
                    off_regular = assembled && self.resume_from(target);
                    h_off = self.max_step();
                    residual
                };
                out.put(SweepRow {
                    k,
                    phi: target,
                    x: &self.xc,
                    xdot: None,
                    residual,
                    assembled: false,
                })?;
            }
        }
        ControlFlow::Continue(())
    }

    /// Accepts the batch poses (see [`Sweeper::batch_closed_form`]) along the walk `ks` from
    /// its start at (phi_c, xc) for as long as a sequential closed-form step would have
    /// reached each in one step: the input gap within the step limit h and within the motion
    /// limit at the current velocity, the dyads away from their limits, the motion within
    /// twice the limit (at the current input itself the current pose is repeated). Leaves the
    /// last accepted pose in (xc, xdot_c) and `ks` at the first entry not accepted.
    fn accept_batch(
        &mut self,
        ks: &mut std::iter::Peekable<impl Iterator<Item = usize>>,
        phi_c: &mut f64,
        h: &mut f64,
        phis: &[f64],
        out: &mut Sweep,
    ) {
        let n_x = self.n_x;
        let limit = self.settings.max_displacement * self.solver.length;
        let max_step = self.max_step();
        let positions_only = self.batch.positions_only;
        // The current pose: row `cur` of `out`, or (xc, xdot_c) before the first is accepted.
        let mut cur: Option<usize> = None;
        let mut vmax = max_abs(&self.xdot_c);
        let mut accepted = 0;
        while let Some(&k) = ks.peek() {
            let target = phis[k];
            let row = k * n_x;
            if target == *phi_c {
                // The pose at phi_c itself, as the sequential path writes it.
                match cur {
                    Some(c) => {
                        out.x.copy_within(c * n_x..(c + 1) * n_x, row);
                        if !positions_only {
                            out.xdot.copy_within(c * n_x..(c + 1) * n_x, row);
                        }
                    }
                    None => {
                        out.x[row..row + n_x].copy_from_slice(&self.xc);
                        if !positions_only {
                            out.xdot[row..row + n_x].copy_from_slice(&self.xdot_c);
                        }
                    }
                }
            } else {
                let step = (target - *phi_c).abs();
                let x = &out.x[row..row + n_x];
                let moved = match cur {
                    Some(c) => max_abs_diff(x, &out.x[c * n_x..(c + 1) * n_x]),
                    None => max_abs_diff(x, &self.xc),
                };
                // A negative squared margin: a dyad that cannot close.
                let m2 = self.batch.margin2[k];
                let margin = if m2 >= 0.0 { m2.sqrt() } else { -1.0 };
                if step > *h
                    || vmax * step > limit
                    || margin < CLOSED_FORM_MARGIN
                    || moved > 2.0 * limit
                {
                    break;
                }
                vmax = if positions_only {
                    self.batch.vmax[k]
                } else {
                    max_abs(&out.xdot[row..row + n_x])
                };
                accepted += 1;
                *phi_c = target;
                *h = (*h * 2.0).min(max_step);
            }
            out.residual[k] = 0.0;
            out.assembled[k] = true;
            out.has_velocity[k] = true;
            cur = Some(k);
            ks.next();
        }
        self.stats.steps += accepted;
        self.stats.closed_form_steps += accepted;
        if let Some(c) = cur {
            self.xc.copy_from_slice(out.pose(c));
            if positions_only {
                // The row's velocity was not kept: the closed form's again, at its input (the
                // same arithmetic as the batch's lane, so the same bits).
                self.xp.copy_from_slice(&self.x0);
                self.xdot_c.fill(0.0);
                let sc = self.batch.sin_cos[c];
                let plan = &self.dyads[0];
                let _ = plan.pass_margin2(sc, &mut self.xp, &mut self.xdot_c);
            } else {
                self.xdot_c.copy_from_slice(out.velocity(c));
            }
            self.solver.lu_valid = false;
        }
    }

    /// Continuation from (phi_c, xc) to `target` on the branch; false when the branch ends.
    /// `target_sc` is (sin, cos) of the target.
    fn continue_to(
        &mut self,
        phi_c: &mut f64,
        h: &mut f64,
        regular: &mut bool,
        target: f64,
        target_sc: (f64, f64),
    ) -> bool {
        let l = self.solver.length;
        while *phi_c != target {
            if !*regular {
                if !self.leave_singular(phi_c, target) {
                    return false;
                }
                *regular = true;
                continue;
            }
            let remaining = target - *phi_c;
            if let Some(fold) = self.folds.ahead {
                let ahead = (fold - *phi_c) * remaining.signum();
                if ahead >= 0.0 && ahead < remaining.abs() {
                    // The branch folds back before the target: it ends at the limit pose.
                    self.xc.copy_from_slice(&self.folds.x);
                    *phi_c = fold;
                    return false;
                }
            }
            let mut step = remaining.abs().min(*h);
            let vmax = max_abs(&self.xdot_c);
            if vmax * step > self.settings.max_displacement * l {
                step = self.settings.max_displacement * l / vmax;
            }
            let step = step.copysign(remaining);
            let last = step == remaining;
            let phi_n = if last { target } else { *phi_c + step };
            // Fast path: the closed-form dyads, away from limit positions and for a motion no
            // larger than a continuation step would allow.
            let sc = if last {
                target_sc
            } else {
                self.cs.input.pair(phi_n)
            };
            if self.closed_form_step(*phi_c, phi_n, sc, l) {
                *phi_c = phi_n;
                self.stats.steps += 1;
                self.stats.closed_form_steps += 1;
                *h = (*h * 2.0).min(self.max_step());
                continue;
            }
            if self.folds.near_limit && self.closed_form_limit(*phi_c, remaining) {
                // The branch ends before the target (at the top of the loop).
                continue;
            }
            for i in 0..self.n_x {
                self.xp[i] = self.xc[i] + step * self.xdot_c[i];
            }
            let predicted_motion = step.abs() * vmax;
            let mut ok = false;
            let mut xp = std::mem::take(&mut self.xp);
            // Chord corrector with the factors from the last pose, then full Newton.
            let mut outcome = self.solver.chord_newton(
                &self.cs,
                &mut xp,
                &self.x0,
                phi_n,
                2 * self.settings.corrector_iterations,
            );
            // Then full Newton from where the chord iteration got to, then from the prediction.
            for restart in [false, true] {
                if outcome.converged {
                    break;
                }
                if restart {
                    for i in 0..self.n_x {
                        xp[i] = self.xc[i] + step * self.xdot_c[i];
                    }
                }
                outcome = self.solver.newton(
                    &self.cs,
                    &mut xp,
                    &self.x0,
                    phi_n,
                    self.settings.corrector_iterations,
                );
            }
            if outcome.converged && outcome.contracting {
                // Correction against the prediction.
                let mut corr: f64 = 0.0;
                for i in 0..self.n_x {
                    let predicted = self.xc[i] + step * self.xdot_c[i];
                    corr = corr.max((xp[i] - predicted).abs());
                }
                if corr <= 0.3 * predicted_motion + 1e-9 * l
                    && self
                        .solver
                        .velocity_from_factors(&self.cs, &xp, &self.x0, phi_n, &mut self.xdot_p)
                        .is_ok()
                {
                    ok = true;
                }
            }
            if ok {
                std::mem::swap(&mut self.xc, &mut xp);
                std::mem::swap(&mut self.xdot_c, &mut self.xdot_p);
                self.xp = xp;
                self.update_closed_form(step);
                *phi_c = phi_n;
                self.stats.steps += 1;
                *h = (*h * 2.0).min(self.max_step());
            } else {
                self.xp = xp;
                self.stats.rejected += 1;
                *h = step.abs() * 0.5;
                if !self.fold_ahead(*phi_c, step) && self.folds.attempts < 2 {
                    self.folds.attempts += 1;
                    self.folds.ahead = self.locate_fold(*phi_c, step.signum());
                    if self.folds.ahead.is_some() {
                        continue;
                    }
                }
                if *h < self.min_step() {
                    return false;
                }
            }
        }
        true
    }

    /// Whether the recorded limit position lies ahead of `phi_c` in the direction of `dir`.
    fn fold_ahead(&self, phi_c: f64, dir: f64) -> bool {
        self.folds
            .ahead
            .is_some_and(|f| (f - phi_c) * dir.signum() > 0.0)
    }

    /// Locates the limit position ahead of (phi_c, xc) within the signed input distance
    /// `reach` in closed form, with the active plan: where one of its dyads becomes tangent
    /// ([`DyadPlan::dyad_limit`]) or its loop closure folds ([`DyadPlan::closure_fold`]).
    /// Both follow the branch itself (its dyad sides, its virtual input), so a limit found is
    /// this branch's end; it is recorded in (fold, x_fold) unless a limit ahead is already
    /// known. False where none is found (the general solver's steps and [`FoldSolver`] then
    /// decide).
    fn closed_form_limit(&mut self, phi_c: f64, reach: f64) -> bool {
        if self.fold_ahead(phi_c, reach) {
            return false;
        }
        let Some(plan) = self.dyads.get(self.active) else {
            return false;
        };
        self.folds.x.copy_from_slice(&self.xc);
        let found = if plan.has_closure() {
            plan.closure_fold(
                &self.x0,
                phi_c,
                self.closure.theta,
                reach,
                self.solver.length,
                &mut self.folds.x,
                &mut self.xdot_p,
                &mut self.closure.xt,
            )
        } else {
            plan.dyad_limit(phi_c, reach, &mut self.folds.x)
        };
        // Ahead (or here: the pose is at its limit) and before the target.
        match found {
            Some(phi_f) if (0.0..reach.abs()).contains(&((phi_f - phi_c) * reach.signum())) => {
                self.folds.ahead = Some(phi_f);
                true
            }
            _ => false,
        }
    }

    /// Locates the limit position ahead of (phi_c, xc) in the direction `dir` directly
    /// ([`FoldSolver`], from the tangent as the null direction), once continuation steps start
    /// failing. The fold counts only if it is ahead, its pose is within the reach of the
    /// branch (|x_f - x_c| <= 4 |phi_f - phi_c| |xdot_c|, the square-root motion near a fold
    /// moving 2 |phi_f - phi_c| |xdot_c|) and its null direction is the tangent's (cosine at
    /// least 0.9): a fold of another branch is not taken for this one's end. Leaves the pose
    /// in `x_fold`.
    fn locate_fold(&mut self, phi_c: f64, dir: f64) -> Option<f64> {
        let n_q = self.cs.n_q;
        self.cs.gather_q(&self.xdot_c, &mut self.folds.v);
        self.folds.x.copy_from_slice(&self.xc);
        let l = self.solver.length;
        let phi_f = self.folds.solver.locate(
            &self.cs,
            &self.x0,
            &mut self.folds.x,
            phi_c,
            &self.folds.v[..n_q],
            l,
        )?;
        let ahead = (phi_f - phi_c) * dir;
        let reach = 4.0 * ahead * max_abs(&self.xdot_c) + 1e-9 * l;
        let aligned = self.folds.solver.null_cosine(&self.folds.v[..n_q]) >= 0.9;
        (ahead > 0.0 && max_abs_diff(&self.folds.x, &self.xc) <= reach && aligned).then_some(phi_f)
    }

    /// Leaves a singular start towards `target`: at a limit or dead-centre pose Phi_q has no
    /// inverse and the tangent predictor is undefined, and the branches through the pose leave
    /// it along the null direction n of Phi_q, x ~ x_c +- a n with a of order sqrt(|dphi|) L.
    /// Levenberg-Marquardt is started from both sides at an input step dphi (the largest
    /// step, then 1/8 and 1/64 of it); a start counts when it assembles with a regular Phi_q,
    /// and of two the one nearer x_c is followed (the one on +n, n's largest entry positive,
    /// when equally near). False when none does: on this side of the start the design does
    /// not move (the branch ends at the start).
    fn leave_singular(&mut self, phi_c: &mut f64, target: f64) -> bool {
        let l = self.solver.length;
        let n_q = self.cs.n_q;
        let remaining = target - *phi_c;
        if n_q == 0 || remaining == 0.0 {
            return false;
        }
        self.cs.residual_and_jacobian(
            &self.xc,
            &self.x0,
            *phi_c,
            &mut self.solver.phi,
            &mut self.solver.jac,
        );
        let (dir, _) = null_direction(&self.solver.jac, n_q);
        let first = remaining.abs().min(self.max_step());
        for delta in [first, first / 8.0, first / 64.0] {
            let phi_n = *phi_c + delta.copysign(remaining);
            let a = delta.sqrt() * l;
            let mut best = f64::INFINITY;
            for sign in [1.0, -1.0] {
                self.xp.copy_from_slice(&self.xc);
                self.cs.add_q(&mut self.xp, dir.as_slice(), sign * a);
                let assembled = self
                    .solver
                    .levenberg_marquardt(&self.cs, &mut self.xp, &self.x0, phi_n)
                    .assembled();
                if !assembled
                    || self
                        .solver
                        .velocity(&self.cs, &self.xp, &self.x0, phi_n, &mut self.xdot_p)
                        .is_err()
                {
                    continue;
                }
                let distance = max_abs_diff(&self.xp, &self.xc);
                if distance < best {
                    best = distance;
                    self.singular.x.copy_from_slice(&self.xp);
                    self.singular.xdot.copy_from_slice(&self.xdot_p);
                }
            }
            if best.is_finite() {
                self.xc.copy_from_slice(&self.singular.x);
                self.xdot_c.copy_from_slice(&self.singular.xdot);
                self.solver.lu_valid = false;
                let step = phi_n - *phi_c;
                *phi_c = phi_n;
                self.stats.steps += 1;
                self.update_closed_form(step);
                return true;
            }
        }
        false
    }

    /// Prepares continuation from an assembled pose xc at `phi` found by Levenberg-Marquardt:
    /// its velocity, and the closed form's dyad sides and virtual input read from it (with no
    /// history). False where Phi_q is singular there.
    fn resume_from(&mut self, phi: f64) -> bool {
        if self
            .solver
            .velocity(&self.cs, &self.xc, &self.x0, phi, &mut self.xdot_c)
            .is_err()
        {
            return false;
        }
        self.update_closed_form(0.0);
        self.closure.history = [None; 3];
        true
    }

    /// The start of the closest configuration at `phi_n` from the one at `phi_c` (in `xc`):
    /// where the one before (at `closest_prev`) continues the same path of minima, their
    /// secant extrapolated to `phi_n` if 1/2 |Phi|^2 is lower there than at `xc` (the minima
    /// move smoothly with the input, and a start near the next one saves the damped Newton
    /// iterations that a start at the last one spends following its valley). Leaves the
    /// configuration at `phi_c` in `x_closest_prev`.
    fn predict_closest(&mut self, phi_c: f64, phi_n: f64) {
        let secant = self
            .closest
            .prev
            .filter(|_| self.closest.lambda.is_some())
            .map(|phi_p| (phi_n - phi_c) / (phi_c - phi_p))
            .filter(|t| t.is_finite() && t.abs() <= 4.0);
        if let Some(t) = secant {
            for i in 0..self.n_x {
                self.closest.x_pred[i] = self.xc[i] + t * (self.xc[i] - self.closest.x_prev[i]);
            }
        }
        self.closest.x_prev.copy_from_slice(&self.xc);
        if secant.is_some() {
            let at_last = self
                .solver
                .residual_value(&self.cs, &self.xc, &self.x0, phi_n);
            let predicted =
                self.solver
                    .residual_value(&self.cs, &self.closest.x_pred, &self.x0, phi_n);
            if predicted < at_last {
                self.xc.copy_from_slice(&self.closest.x_pred);
            }
        }
    }

    /// Levenberg-Marquardt continued from (phi_c, xc) to `target`; returns the residual and
    /// whether the configuration at `target` assembles.
    fn track_closest(&mut self, phi_c: &mut f64, target: f64) -> (f64, bool) {
        if !(target.is_finite() && phi_c.is_finite()) {
            return (f64::INFINITY, false); // no input to walk to (a non-finite design)
        }
        loop {
            let remaining = target - *phi_c;
            let step = remaining.abs().min(self.closest_step()).copysign(remaining);
            let phi_n = if step == remaining {
                target
            } else {
                *phi_c + step
            };
            let budget = self.solver.settings.lm_max_iterations;
            self.solver.settings.lm_max_iterations = self.settings.closest_iterations;
            let start = self
                .closest
                .lambda
                .map_or(LmStart::default(), |lambda| LmStart {
                    second_order: true,
                    lambda: Some(lambda),
                });
            self.predict_closest(*phi_c, phi_n);
            let outcome = self.solver.levenberg_marquardt_from(
                &self.cs,
                &mut self.xc,
                &self.x0,
                phi_n,
                start,
            );
            self.closest.lambda = (!outcome.assembled()).then_some(outcome.lambda);
            self.closest.prev = self.closest.lambda.map(|_| *phi_c);
            self.solver.settings.lm_max_iterations = budget;
            *phi_c = phi_n;
            if phi_n == target {
                return (outcome.residual, outcome.assembled());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::MechanismBuilder;

    /// Where the batch of poses ends before the walk does (at a limit), the walk goes on from
    /// the last accepted pose and its velocity: positions alone hand over the same bits.
    #[test]
    fn a_batch_of_positions_alone_hands_over_the_pose_and_velocity_of_a_full_batch() {
        // The paper's four-bar with its pivot B at (5, 0): it reaches a limit going up.
        let m = MechanismBuilder::new()
            .fixed("A", 0.0, 0.0)
            .fixed("B", 5.0, 0.0)
            .point("P1", 0.0, 2.5)
            .point("P2", 2.0, 2.5)
            .body("link1", ["A", "B"])
            .body("link2", ["A", "P1"])
            .body("link3", ["P1", "P2"])
            .body("link4", ["B", "P2"])
            .drive_segment("P1", "P2")
            .build()
            .unwrap();
        let phis: Vec<f64> = (0..=360).map(|k| f64::from(k).to_radians()).collect();
        let handed_over = |positions_only: bool| {
            let mut s = Sweeper::new(&m);
            s.prepare_inputs(&phis);
            s.batch.positions_only = positions_only;
            let mut out = Sweep::default();
            out.reset(s.n_x, &phis);
            assert!(s.batch_closed_form(&mut out), "no closure: a batch");
            assert!(s.start(), "regular at phi = 0");
            let mut ks = (0..phis.len()).peekable();
            let (mut phi_c, mut h) = (0.0, s.settings.max_step);
            s.accept_batch(&mut ks, &mut phi_c, &mut h, &phis, &mut out);
            let bits = |v: &[f64]| v.iter().map(|a| a.to_bits()).collect::<Vec<_>>();
            (bits(&s.xc), bits(&s.xdot_c), phi_c, h, ks.peek().copied())
        };
        let full = handed_over(false);
        let positions = handed_over(true);
        let next = full.4.expect("the batch ends before the walk");
        assert!(next > 10, "the batch reached input {next}");
        assert!(full.1.iter().any(|&v| v != 0), "a moving pose");
        assert_eq!(positions, full);
    }
}
