//! # centrode
//!
//! Planar mechanism analysis and synthesis in nodal (natural) coordinates.
//!
//! A mechanism is a set of named points with initial coordinates `x0` and rigid bodies given as
//! lists of points; bodies sharing a point are joined by a revolute joint there. One input phi
//! drives it: the absolute rotation of a segment or the rotation of one body relative to
//! another. The constraint equations Phi(q, x0, phi) = 0 follow from the topology; for each
//! input the position problem is solved by Newton-Raphson with continuation (closed-form dyads
//! where the topology allows), and by Levenberg-Marquardt on f = 1/2 |Phi|^2 where the design
//! cannot assemble, whose residual then says how far it is from assembling. Instant centres of
//! any body relative to any other come from the Aronhold-Kennedy theorem and, independently,
//! from the velocity analysis Phi_q qdot = -Phi_phi; a centre at infinity is a value.
//!
//! Synthesis optimizes chosen initial coordinates z so that an instant-centre trajectory or a
//! coupler path follows a target: F(z) = sum w d^2 with a bounded centre distance and the
//! assembly residual as penalty, its gradient by the adjoint of Phi_q, a residual-vector form
//! for least-squares methods, and constraints apart for SQP. Gradient-based (L-BFGS,
//! Levenberg-Marquardt, SQP) and derivative-free (Nelder-Mead, PSO, DE, CMA-ES) optimizers run
//! behind one interface.
//!
//! ## Data flow
//!
//! [`problem`] (file, schema and validation) -> [`kinematics`] (mechanism, constraints,
//! position, sweep, instant centres) -> [`analysis`] -> [`synthesis`] (objective) ->
//! [`optim`] (optimizers) -> [`report`] (files and plots, feature `report`). [`numeric`] holds
//! the planar helpers.
//!
//! ## Example
//!
//! A crank-rocker built in code, swept over a turn of its crank, with the coupler's instant
//! centre relative to the ground:
//!
//! ```
//! use centrode::analysis::{analyze, AnalysisRequest};
//! use centrode::kinematics::{Icr, MechanismBuilder};
//!
//! let mech = MechanismBuilder::new()
//!     .fixed("A", 0.0, 0.0)
//!     .fixed("D", 4.0, 0.0)
//!     .point("B", 0.0, 1.0)
//!     .point("C", 3.5, 3.0)
//!     .body("ground", ["A", "D"])
//!     .body("crank", ["A", "B"])
//!     .body("coupler", ["B", "C"])
//!     .body("rocker", ["D", "C"])
//!     .drive_relative("crank", "ground")
//!     .build()?;
//! let coupler = mech.body_index("coupler").unwrap();
//! let ground = mech.body_index("ground").unwrap();
//! let request = AnalysisRequest::degrees(0.0, 360.0, 10.0).with_centre(coupler, ground);
//! let result = analyze(&mech, &request);
//! assert_eq!(result.summary().assembled, 37); // a crank-rocker turns fully
//! // At phi = 0 the crank AB is vertical: the coupler's centre lies on line AB (x = 0).
//! let Icr::Finite(c) = result.centres_at(0)[0] else { panic!("finite centre expected") };
//! assert!(c.x.abs() < 1e-9);
//! # Ok::<(), centrode::error::MechanismError>(())
//! ```

#![warn(missing_docs)]
// The kernels index several arrays with the subscripts of their equations, in the operation
// order that keeps batch and step-by-step results identical bit for bit.
#![allow(clippy::needless_range_loop)]

pub mod analysis;
#[cfg(feature = "campaign")]
pub mod campaign;
pub mod error;
pub mod files;
pub mod homotopy;
pub mod kinematics;
pub mod numeric;
pub mod optim;
pub mod problem;
#[cfg(feature = "report")]
pub mod report;
pub mod synthesis;

pub use analysis::{analyze, Analysis, AnalysisRequest};
pub use error::{MechanismError, ProblemError};
pub use kinematics::{Icr, Mechanism, MechanismBuilder};
pub use problem::Problem;
pub use synthesis::SynthesisProblem;
