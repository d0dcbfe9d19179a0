//! Smooth test problems with known optima, for the optimizers' own tests and benchmarks.

use super::{Objective, Worker};

/// The Rosenbrock function sum 100 (x_(i+1) - x_i^2)^2 + (1 - x_i)^2, minimum 0 at (1, ..., 1),
/// as residuals 10 (x_(i+1) - x_i^2) and 1 - x_i, on the box [-2, 2]^n, from (-1.2, 1, ...).
/// With `constrained`, the constraint sum x_i <= n - 0.5 moves the optimum off (1, ..., 1).
#[derive(Debug, Clone, Copy)]
pub struct Rosenbrock {
    pub n: usize,
    pub constrained: bool,
}

/// Evaluator of [`Rosenbrock`].
pub struct RosenbrockWorker {
    n: usize,
    constrained: bool,
    separate: bool,
}

impl Objective for Rosenbrock {
    type Worker<'a> = RosenbrockWorker;
    fn dim(&self) -> usize {
        self.n
    }
    fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![-2.0; self.n], vec![2.0; self.n])
    }
    fn initial(&self) -> Vec<f64> {
        (0..self.n)
            .map(|i| if i % 2 == 0 { -1.2 } else { 1.0 })
            .collect()
    }
    fn worker(&self) -> RosenbrockWorker {
        RosenbrockWorker {
            n: self.n,
            constrained: self.constrained,
            separate: false,
        }
    }
}

/// Weight of the constraint penalty when it is part of F.
const RHO: f64 = 1e3;

impl RosenbrockWorker {
    fn violation(&self, z: &[f64]) -> f64 {
        if self.constrained {
            z.iter().sum::<f64>() - (self.n as f64 - 0.5)
        } else {
            f64::NEG_INFINITY
        }
    }
}

impl Worker for RosenbrockWorker {
    fn value(&mut self, z: &[f64]) -> f64 {
        let mut r = vec![0.0; self.n_residuals()];
        self.residuals(z, &mut r, None)
    }

    fn value_and_gradient(&mut self, z: &[f64], grad: &mut [f64]) -> f64 {
        let m = self.n_residuals();
        let (mut r, mut j) = (vec![0.0; m], vec![0.0; m * self.n]);
        let f = self.residuals(z, &mut r, Some(&mut j));
        for v in 0..self.n {
            grad[v] = (0..m).map(|i| 2.0 * j[i * self.n + v] * r[i]).sum();
        }
        f
    }

    fn n_residuals(&self) -> usize {
        2 * (self.n - 1) + usize::from(self.constrained && !self.separate)
    }

    fn residuals(&mut self, z: &[f64], r: &mut [f64], mut jac: Option<&mut [f64]>) -> f64 {
        let n = self.n;
        if let Some(j) = jac.as_deref_mut() {
            j.fill(0.0);
        }
        for i in 0..n - 1 {
            r[2 * i] = 10.0 * (z[i + 1] - z[i] * z[i]);
            r[2 * i + 1] = 1.0 - z[i];
            if let Some(j) = jac.as_deref_mut() {
                j[2 * i * n + i] = -20.0 * z[i];
                j[2 * i * n + i + 1] = 10.0;
                j[(2 * i + 1) * n + i] = -1.0;
            }
        }
        if self.constrained && !self.separate {
            let g = self.violation(z);
            let m = 2 * (n - 1);
            r[m] = RHO.sqrt() * g.max(0.0);
            if let Some(j) = jac.as_deref_mut() {
                for v in 0..n {
                    j[m * n + v] = if g > 0.0 { RHO.sqrt() } else { 0.0 };
                }
            }
        }
        r.iter().map(|v| v * v).sum()
    }

    fn n_constraints(&self) -> usize {
        usize::from(self.constrained)
    }

    fn constraints(&mut self, z: &[f64], g: &mut [f64], jac: &mut [f64]) {
        if self.constrained {
            g[0] = self.violation(z);
            jac[..self.n].fill(1.0);
        }
    }

    fn separate_constraints(&mut self) {
        self.separate = true;
    }

    fn constraint_penalty(&self, g: &[f64]) -> f64 {
        g.iter().map(|v| RHO * v.max(0.0).powi(2)).sum()
    }
}
