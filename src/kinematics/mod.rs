//! Kinematics in nodal coordinates: the mechanism and its topology, the constraint equations
//! with their Jacobians, position analysis (Newton with continuation, Levenberg-Marquardt where
//! a design cannot assemble, closed-form dyads), sweeps over the input, body angles and their
//! rates ([`motion`]), and instant centres.
//!
//! Data flow: [`MechanismBuilder`] -> [`Mechanism`] -> [`ConstraintSet`] -> [`position`] and
//! closed-form dyads -> [`Sweeper`] -> [`IcrSolver`].

pub mod builder;
pub mod constraints;
pub(crate) mod dyads;
pub mod fold;
pub mod icr;
pub mod mechanism;
pub mod motion;
pub mod passengers;
pub mod position;
pub mod sweep;

pub use builder::{DriverByName, MechanismBuilder};
pub use constraints::{ConstraintSet, InputKind};
pub use dyads::{DyadJoint, DyadPlan};
pub use icr::{Icr, IcrSolver};
pub use mechanism::{Body, Driver, FourBarLoop, Grashof, Joint, Mechanism, Point};
pub use sweep::{Sweep, SweepSettings, SweepStats, Sweeper};
