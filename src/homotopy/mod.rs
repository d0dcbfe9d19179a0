//! Polynomial homotopy continuation: every isolated solution of a square polynomial system
//! F(x) = 0, x in C^n, by tracking the solutions of a start system G with known solutions to
//! those of F along
//!
//!   H(x, t) = (1 - t) gamma G(x) + t F(x),   t from 0 to 1,
//!
//! with a random complex gamma (the "gamma trick": for all but finitely many gamma no path
//! meets a singularity for t in [0, 1)). The start system is the total-degree one,
//! G_i(x) = x_i^(d_i) - 1, d_i = deg F_i, whose prod d_i solutions (the Bezout number) are
//! the tuples of roots of unity.
//!
//! Paths are tracked in projective space: x = (z_1, ..., z_n) / z_0 with the homogenised
//! systems F^(z), G^(z) (G^_i = z_i^(d_i) - z_0^(d_i)) and a random affine chart a . z = 1,
//! so that paths whose solutions go to infinity stay bounded (they end with z_0 -> 0). Each
//! path is followed by a fourth-order Runge-Kutta predictor on dz/dt = -H_z^(-1) H_t and a
//! Newton corrector, with the step halved where the corrector fails to contract and grown
//! after successes. Endpoints are refined by Newton's method on F^ at t = 1 and classified:
//! finite and nonsingular, finite and singular (an ill-conditioned Jacobian), at infinity
//! (|z_0| small), or failed. A path that does not end at a nonsingular solution is decided
//! by the Cauchy endgame ([`endgame`]): loops about t = 1 in the complex plane give its
//! winding number and its end to full precision, finite (a singular root) or at infinity.
//!
//! Each finite nonsingular endpoint is put to Smale's alpha test ([`certify`]): certified
//! where alpha < alpha_0, in floating point with the bounds stated there.
//!
//! Where the unknowns fall into groups of low degree, the linear-product start system of
//! [`multihomogeneous`] has fewer paths (the multihomogeneous Bezout number).
//!
//! Where a family's solutions are known at generic parameters ([`parameter`]), an instance
//! is solved by the parameter homotopy from them, one path per solution; monodromy
//! ([`monodromy`]) finds those generic solutions from one, each orbit of the family's
//! symmetry once.
//!
//! Paths are independent: they are tracked in parallel (rayon) and each is deterministic
//! given the seed that draws gamma and the chart, so the result does not depend on the number
//! of threads.

pub mod certify;
pub mod endgame;
pub mod families;
pub mod linear;
pub mod monodromy;
pub mod multihomogeneous;
pub mod parameter;
pub mod polynomial;
pub mod solve;
pub mod tracker;

/// A complex number of f64.
pub type C64 = nalgebra::Complex<f64>;

pub use monodromy::{monodromy_solve, Monodromy, MonodromySettings};
pub use multihomogeneous::{multihomogeneous_bezout, solve_multihomogeneous};
pub use parameter::{track_segment, ParameterHomotopy, ParametrizedSystem};
pub use polynomial::{Polynomial, PolynomialSystem};
pub use solve::{
    solve, solve_from, Endpoint, RealSolution, Solution, Solutions, SolveError, SolveSettings,
};
