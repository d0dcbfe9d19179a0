//! Synthesis: design vectors, targets, the objective with its exact gradient, and parallel
//! candidate evaluation.
//!
//! A design z (free initial coordinates and free input values) is scored by sweeping the
//! inputs its targets need on the branch of its initial configuration. Each target point adds
//! `w d^2`, d the distance between the achieved point (instant centre or path point) and the
//! target; a centre uses the smooth bounded distance d^2 = R^2 |e|^2 / (R^2 + |e|^2), which
//! stays informative and finite as the centre runs off to infinity near a limit position (in
//! homogeneous coordinates it is smooth through infinity). Where the design does not assemble
//! on that branch, the point adds `w R^2 + mu (1/2 |Phi|^2) / L^2` instead, with 1/2 |Phi|^2 the
//! residual of the closest configuration: the objective is finite everywhere and leads back to
//! designs that assemble.
//!
//! Data flow: [`SynthesisProblem`] (validated from a problem file by
//! [`crate::problem::Problem::synthesis`]) -> [`Evaluator`] (objective, gradient, residuals,
//! constraints) -> the optimizer traits ([`optimize`]) -> [`report`].

pub mod builder;
pub mod burmester;
pub mod exact_starts;
pub mod four_poses;
pub mod freudenstein;
pub mod model;
pub mod nine_point;
pub mod objective;
pub mod optimize;
pub mod report;
mod residuals;
pub mod targets;
pub mod timed_path;

pub use builder::{SynthesisBuilder, TargetRequest};
pub use model::SynthesisProblem;
pub use objective::{Evaluator, PointResult};
pub use optimize::{
    measure_gradient_cost, objectives, objectives_until, synthesize, with_threads, SynthOptions,
};
pub use report::SynthReport;
pub use residuals::{ResidualEntry, ResidualKind};
