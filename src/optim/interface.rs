//! What an optimizer needs of a problem: small capability traits.
//!
//! A [`OptimizationProblem`] has a box of bounds, a start design and per-thread evaluators. An evaluator
//! computes, on its own buffers,
//! - the objective f(z) ([`Cost`]) and its gradient ([`Gradient`]),
//! - a residual vector r(z) with f = |r|^2 and its Jacobian ([`LeastSquares`]),
//! - constraints g(z) <= 0 with their Jacobian and the penalty rho sum max(0, g)^2 that an
//!   unconstrained method adds to f ([`Constrained`]),
//! - and the penalized objective F = f + penalty in all three forms ([`Penalty`]), which the
//!   evaluator may compute in one pass.
//!
//! [`Penalized`] wraps an evaluator so that its [`Cost`], [`Gradient`] and [`LeastSquares`]
//! are those of F: the methods that know nothing of constraints (L-BFGS, Levenberg-Marquardt,
//! Nelder-Mead, the population methods) evaluate through it, SQP evaluates f and g apart.

/// A problem over a box of design vectors.
pub trait OptimizationProblem: Sync {
    /// Evaluates designs on its own buffers (one per thread).
    type Evaluator<'a>: Cost + Gradient + LeastSquares + Constrained + Penalty + Send
    where
        Self: 'a;
    /// Number of variables.
    fn dim(&self) -> usize;
    /// Lower and upper bounds.
    fn bounds(&self) -> (Vec<f64>, Vec<f64>);
    /// The design to start from.
    fn initial(&self) -> Vec<f64>;
    /// A sub-box where random starts are likelier to be good (default: the bounds).
    fn start_box(&self) -> (Vec<f64>, Vec<f64>) {
        self.bounds()
    }
    /// A fresh evaluator.
    fn evaluator(&self) -> Self::Evaluator<'_>;
    /// Designs known to be good starts (exact solutions of part of the problem), which
    /// `auto` puts in its first exploration sample (default: none).
    fn seeds(&self) -> Vec<Vec<f64>> {
        Vec::new()
    }
}

/// The objective f(z).
pub trait Cost {
    /// f(z).
    fn cost(&mut self, z: &[f64]) -> f64;
}

/// The objective and its gradient.
pub trait Gradient: Cost {
    /// f(z), with its gradient written into `grad`.
    fn cost_and_gradient(&mut self, z: &[f64], grad: &mut [f64]) -> f64;
}

/// The objective as a sum of squares f = |r|^2.
pub trait LeastSquares {
    /// Length m of r.
    fn n_residuals(&self) -> usize;
    /// r(z) into `r` and, if asked, the Jacobian dr/dz (row-major m x n); returns f.
    fn residuals(&mut self, z: &[f64], r: &mut [f64], jac: Option<&mut [f64]>) -> f64;
}

/// Constraints g(z) <= 0.
pub trait Constrained {
    /// Number of constraints.
    fn n_constraints(&self) -> usize {
        0
    }
    /// g(z) into `g` and its Jacobian (row-major) into `jac`.
    fn constraints(&mut self, _z: &[f64], _g: &mut [f64], _jac: &mut [f64]) {}
    /// The penalty P(g) = rho sum max(0, g)^2 that F = f + P adds for constraint values g.
    fn penalty(&self, _g: &[f64]) -> f64 {
        0.0
    }
    /// The largest g counted as satisfied (default 1e-9).
    fn feasibility_tolerance(&self) -> f64 {
        1e-9
    }
    /// Whether design z is a design at all, beyond its constraints: a mechanism that
    /// assembles at every input its targets need (default: always). A design that does not
    /// is never feasible, whatever its constraint values.
    fn assembles(&mut self, _z: &[f64]) -> bool {
        true
    }
}

/// Whether design z is feasible: it [assembles](Constrained::assembles) and every
/// constraint holds within the [tolerance](Constrained::feasibility_tolerance).
pub fn is_feasible<E: Constrained>(ev: &mut E, z: &[f64]) -> bool {
    ev.assembles(z) && crate::optim::auto::max_violation(ev, z) <= ev.feasibility_tolerance()
}

/// The penalized objective F = f + P(g(z)) in the forms of [`Cost`], [`Gradient`] and
/// [`LeastSquares`] (the residual vector has one more entry sqrt(rho) max(0, g) per
/// constraint sample). Without constraints these are f itself.
pub trait Penalty {
    /// F(z).
    fn penalized_cost(&mut self, z: &[f64]) -> f64;
    /// F(z) and its gradient.
    fn penalized_cost_and_gradient(&mut self, z: &[f64], grad: &mut [f64]) -> f64;
    /// Length of the residual vector of F.
    fn n_penalized_residuals(&self) -> usize;
    /// Residuals of F and, if asked, their Jacobian; returns F.
    fn penalized_residuals(&mut self, z: &[f64], r: &mut [f64], jac: Option<&mut [f64]>) -> f64;
}

/// An evaluator seen through its penalized objective F = f + P(g).
#[derive(Debug, Clone)]
pub struct Penalized<E>(pub E);

impl<E: Penalty> Cost for Penalized<E> {
    fn cost(&mut self, z: &[f64]) -> f64 {
        self.0.penalized_cost(z)
    }
}

impl<E: Penalty> Gradient for Penalized<E> {
    fn cost_and_gradient(&mut self, z: &[f64], grad: &mut [f64]) -> f64 {
        self.0.penalized_cost_and_gradient(z, grad)
    }
}

impl<E: Penalty> LeastSquares for Penalized<E> {
    fn n_residuals(&self) -> usize {
        self.0.n_penalized_residuals()
    }
    fn residuals(&mut self, z: &[f64], r: &mut [f64], jac: Option<&mut [f64]>) -> f64 {
        self.0.penalized_residuals(z, r, jac)
    }
}
