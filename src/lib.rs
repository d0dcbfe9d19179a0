//! # centrode
//!
//! Planar mechanism analysis and synthesis in nodal (natural) coordinates.
//!
//! A mechanism is a set of named points with initial coordinates `x0` and rigid bodies given as
//! lists of points; bodies sharing a point are joined by a revolute joint there. One input phi
//! drives it: the absolute rotation of a segment or the rotation of one body relative to
//! another. The constraint equations Phi(q, x0, phi) = 0 follow from the topology
//! ([`constraints`]); for each input the position problem is solved by Newton-Raphson with
//! continuation, and by Levenberg-Marquardt on f = 1/2 |Phi|^2 where the design cannot
//! assemble ([`position`], [`sweep`]). Instant centres of any body relative to any other come
//! from the Aronhold-Kennedy theorem and, independently, from the velocity analysis
//! Phi_q qdot = -Phi_phi ([`icr`]).
//!
//! Topologies that decompose into dyads, directly or after one virtual input with a 1-D loop
//! closure (the Watt six-bar), are also solved in closed form ([`dyads`]), the sweep's fast path;
//! its kernels are written once over [`lanes::Real`], for one input or four at once.
//!
//! Synthesis ([`synthesis`]) optimizes chosen initial coordinates z so that an instant-centre
//! trajectory or a coupler path follows a target: F(z) = sum w d^2 with a bounded centre
//! distance and the assembly residual as penalty, its gradient by the adjoint of Phi_q, and a
//! residual-vector form for least-squares methods. [`optim`] holds gradient-based
//! (L-BFGS, Levenberg-Marquardt, SQP with clarabel) and derivative-free (Nelder-Mead, PSO, DE,
//! CMA-ES) optimizers behind one interface; [`jobs`] are the command-line jobs.
//!
//! The data flow: [`problem`] (file) -> [`model`] -> [`constraints`] -> [`position`] /
//! [`dyads`] -> [`sweep`] -> [`icr`] -> [`analysis`] / [`synthesis`] -> [`optim`] ->
//! [`jobs`], [`report`], [`plot`].

pub mod analysis;
pub mod constraints;
pub mod dyads;
pub mod error;
pub mod icr;
pub mod jobs;
pub mod lanes;
pub mod linalg;
pub mod math;
pub mod model;
pub mod optim;
pub mod plot;
pub mod position;
pub mod problem;
pub mod report;
pub mod sweep;
pub mod synthesis;

pub use error::ProblemError;
pub use icr::Icr;
pub use model::Mechanism;
pub use problem::Problem;
