//! Settings of the optimizers: one struct per method, each with documented defaults and a
//! validation, read from a problem file's `[synthesis.optimizer]` table
//! (`[synthesis.optimizer.de] cr = 0.9`) and written into `result.json`.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// A setting outside its valid range.
#[derive(Debug, Error, Clone, PartialEq)]
#[error("[synthesis.optimizer.{method}].{setting}: {message}")]
pub struct SettingsError {
    /// The method's table (`de`, `lbfgs`, ...), or `multistart` / `hybrid`.
    pub method: &'static str,
    /// The setting's key.
    pub setting: &'static str,
    /// What is wrong, with the value.
    pub message: String,
}

fn check(
    ok: bool,
    method: &'static str,
    setting: &'static str,
    message: String,
) -> Result<(), SettingsError> {
    if ok {
        Ok(())
    } else {
        Err(SettingsError {
            method,
            setting,
            message,
        })
    }
}

fn positive(method: &'static str, setting: &'static str, v: f64) -> Result<(), SettingsError> {
    check(
        v.is_finite() && v > 0.0,
        method,
        setting,
        format!("must be positive and finite, got {v}"),
    )
}

fn unit(method: &'static str, setting: &'static str, v: f64) -> Result<(), SettingsError> {
    check(
        (0.0..=1.0).contains(&v),
        method,
        setting,
        format!("must lie in [0, 1], got {v}"),
    )
}

/// Settings of every optimizer and of the ways they are combined.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct Settings {
    /// Seed of every random choice (default 1).
    pub seed: u64,
    /// The `auto` strategy.
    pub auto: AutoSettings,
    /// Multi-start of the local methods.
    pub multistart: MultistartSettings,
    /// Global search followed by local polish (`de+lbfgs`).
    pub hybrid: HybridSettings,
    /// L-BFGS.
    pub lbfgs: LbfgsSettings,
    /// Levenberg-Marquardt.
    pub lm: LmSettings,
    /// Sequential quadratic programming.
    pub sqp: SqpSettings,
    /// Nelder-Mead.
    pub nelder_mead: NelderMeadSettings,
    /// Differential evolution.
    pub de: DeSettings,
    /// Particle swarm.
    pub pso: PsoSettings,
    /// CMA-ES.
    pub cmaes: CmaesSettings,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            seed: 1,
            auto: AutoSettings::default(),
            multistart: MultistartSettings::default(),
            hybrid: HybridSettings::default(),
            lbfgs: LbfgsSettings::default(),
            lm: LmSettings::default(),
            sqp: SqpSettings::default(),
            nelder_mead: NelderMeadSettings::default(),
            de: DeSettings::default(),
            pso: PsoSettings::default(),
            cmaes: CmaesSettings::default(),
        }
    }
}

impl Settings {
    /// Checks every setting.
    pub fn validate(&self) -> Result<(), SettingsError> {
        self.auto.validate()?;
        self.multistart.validate()?;
        self.hybrid.validate()?;
        self.lbfgs.validate()?;
        self.lm.validate()?;
        self.sqp.validate()?;
        self.nelder_mead.validate()?;
        self.de.validate()?;
        self.pso.validate()?;
        self.cmaes.validate()
    }

    /// Sets the population of every population method (0: each method's automatic size).
    pub fn with_population(mut self, population: usize) -> Self {
        self.de.population = population;
        self.pso.particles = population;
        self.cmaes.population = population;
        self
    }
}

/// `auto`: exploration, raced Levenberg-Marquardt solves, a stopping rule and a constrained
/// polish (see [`crate::optim::Method::Auto`]).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct AutoSettings {
    /// Exploration sample per variable (default 20; 32 to 4096 in all).
    pub samples_per_variable: usize,
    /// Starts raced together (default 8).
    pub race_width: usize,
    /// Evaluations of a race's first stage (default 40); the second gets 4 times as many.
    pub probe: u64,
    /// Evaluations a start may use in all (default 3000).
    pub start_cap: u64,
    /// Independent starts that must find the best minimum (default 3).
    pub confirmations: usize,
    /// Stop when the best value did not improve over this share of the evaluations made
    /// (default 0.5).
    pub stall_share: f64,
    /// What counts as an improvement: the best value lower by this share of it (default
    /// 1e-3).
    pub improvement: f64,
    /// Objectives closer than this are one minimum (with designs within 1e-4 of each range;
    /// default 1e-20).
    pub basin_floor: f64,
    /// Put the problem's exact starts (its seeds: the four-bars through five points of a
    /// path target at their crank rotations) in the first sample (default true).
    pub exact_starts: bool,
}

impl Default for AutoSettings {
    fn default() -> Self {
        AutoSettings {
            samples_per_variable: 20,
            race_width: 8,
            probe: 40,
            start_cap: 3000,
            confirmations: 3,
            stall_share: 0.5,
            improvement: 1e-3,
            basin_floor: 1e-20,
            exact_starts: true,
        }
    }
}

impl AutoSettings {
    fn validate(&self) -> Result<(), SettingsError> {
        let at_least_one = |key: &'static str, v: u64| {
            check(v >= 1, "auto", key, format!("must be at least 1, got {v}"))
        };
        at_least_one("samples_per_variable", self.samples_per_variable as u64)?;
        at_least_one("race_width", self.race_width as u64)?;
        at_least_one("probe", self.probe)?;
        at_least_one("confirmations", self.confirmations as u64)?;
        check(
            self.start_cap >= 5 * self.probe,
            "auto",
            "start_cap",
            format!(
                "must be at least 5 probe = {}, got {}",
                5 * self.probe,
                self.start_cap
            ),
        )?;
        check(
            self.stall_share > 0.0 && self.stall_share <= 1.0,
            "auto",
            "stall_share",
            format!("must lie in (0, 1], got {}", self.stall_share),
        )?;
        check(
            self.improvement > 0.0 && self.improvement < 1.0,
            "auto",
            "improvement",
            format!("must lie in (0, 1), got {}", self.improvement),
        )?;
        check(
            self.basin_floor.is_finite() && self.basin_floor >= 0.0,
            "auto",
            "basin_floor",
            format!("must be finite and non-negative, got {}", self.basin_floor),
        )
    }
}

/// Multi-start: the problem's design first, then Latin-hypercube starts, half in the
/// problem's start box and half over the bounds, run in parallel rounds of four.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct MultistartSettings {
    /// Number of starts; 0 (default): as many as the budget allows, `start_cap` each.
    pub starts: usize,
    /// Evaluations one start may use when `starts` is 0 (default 1000); with a number of
    /// starts each gets the budget / starts, between 20 and 5 `start_cap`.
    pub start_cap: u64,
}

impl Default for MultistartSettings {
    fn default() -> Self {
        MultistartSettings {
            starts: 0,
            start_cap: 1_000,
        }
    }
}

impl MultistartSettings {
    fn validate(&self) -> Result<(), SettingsError> {
        check(
            self.start_cap >= 1,
            "multistart",
            "start_cap",
            "must be at least 1".into(),
        )
    }
}

/// A global method on a share of the budget, then a local one from its best designs.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct HybridSettings {
    /// Share of the evaluations the global method gets (default 0.5).
    pub global_share: f64,
}

impl Default for HybridSettings {
    fn default() -> Self {
        HybridSettings { global_share: 0.5 }
    }
}

impl HybridSettings {
    fn validate(&self) -> Result<(), SettingsError> {
        unit("hybrid", "global_share", self.global_share)
    }
}

/// L-BFGS (argmin) with the More-Thuente line search.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct LbfgsSettings {
    /// Correction pairs kept (default 10).
    pub memory: usize,
    /// Stop when the gradient norm (in the unconstrained variables) is below (default 1e-12).
    pub tolerance_grad: f64,
    /// Stop when the relative change of F is below (default 1e-15).
    pub tolerance_cost: f64,
    /// Iterations of one run (default 10000).
    pub max_iters: u64,
}

impl Default for LbfgsSettings {
    fn default() -> Self {
        LbfgsSettings {
            memory: 10,
            tolerance_grad: 1e-12,
            tolerance_cost: 1e-15,
            max_iters: 10_000,
        }
    }
}

impl LbfgsSettings {
    fn validate(&self) -> Result<(), SettingsError> {
        check(
            self.memory >= 1,
            "lbfgs",
            "memory",
            "must be at least 1".into(),
        )?;
        positive("lbfgs", "tolerance_grad", self.tolerance_grad)?;
        positive("lbfgs", "tolerance_cost", self.tolerance_cost)?;
        check(
            self.max_iters >= 1,
            "lbfgs",
            "max_iters",
            "must be at least 1".into(),
        )
    }
}

/// Levenberg-Marquardt on the residual vector, with bounds by projection.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct LmSettings {
    /// Initial damping lambda, relative to diag(J^T J) (default 1e-3); then Nielsen's update:
    /// lambda times max(1/3, 1 - (2 rho - 1)^3) on a step with gain ratio rho, times 2, 4, 8,
    /// ... on steps in a row that do not descend.
    pub initial_damping: f64,
    /// Factor lambda grows by where the damped normal equations are singular (default 10).
    pub damping_factor: f64,
    /// The run stops when lambda exceeds this without a descent (default 1e16).
    pub max_damping: f64,
    /// Converged when an accepted step lowers F by at most this share of F (default 1e-10;
    /// a zero-residual problem still converges to rounding, its steps lower F by orders of
    /// magnitude).
    pub ftol: f64,
    /// Converged when an accepted step moves no variable by more than this, relative to
    /// 1 + |z| (default 1e-13).
    pub xtol: f64,
}

impl Default for LmSettings {
    fn default() -> Self {
        LmSettings {
            initial_damping: 1e-3,
            damping_factor: 10.0,
            max_damping: 1e16,
            ftol: 1e-10,
            xtol: 1e-13,
        }
    }
}

impl LmSettings {
    fn validate(&self) -> Result<(), SettingsError> {
        positive("lm", "initial_damping", self.initial_damping)?;
        positive("lm", "ftol", self.ftol)?;
        positive("lm", "xtol", self.xtol)?;
        check(
            self.damping_factor.is_finite() && self.damping_factor > 1.0,
            "lm",
            "damping_factor",
            format!("must be above 1, got {}", self.damping_factor),
        )?;
        check(
            self.max_damping.is_finite() && self.max_damping > self.initial_damping,
            "lm",
            "max_damping",
            format!(
                "must be finite and above initial_damping, got {}",
                self.max_damping
            ),
        )
    }
}

/// Trust-region SQP with clarabel quadratic programs.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct SqpSettings {
    /// Initial trust region, a share of each variable's range (default 0.1).
    pub initial_trust_region: f64,
    /// Largest trust region, a share of each variable's range (default 1).
    pub max_trust_region: f64,
    /// Interior-point iterations of one quadratic program (default 200).
    pub qp_max_iter: u32,
}

impl Default for SqpSettings {
    fn default() -> Self {
        SqpSettings {
            initial_trust_region: 0.1,
            max_trust_region: 1.0,
            qp_max_iter: 200,
        }
    }
}

impl SqpSettings {
    fn validate(&self) -> Result<(), SettingsError> {
        positive("sqp", "initial_trust_region", self.initial_trust_region)?;
        check(
            self.max_trust_region.is_finite() && self.max_trust_region >= self.initial_trust_region,
            "sqp",
            "max_trust_region",
            format!(
                "must be finite and at least initial_trust_region, got {}",
                self.max_trust_region
            ),
        )?;
        check(
            self.qp_max_iter >= 1,
            "sqp",
            "qp_max_iter",
            "must be at least 1".into(),
        )
    }
}

/// Nelder-Mead (argmin) in the unconstrained coordinates of the sine map of the box.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct NelderMeadSettings {
    /// Edge of the initial simplex, radians of the sine map (default 0.3).
    pub simplex_size: f64,
    /// Stop when the standard deviation of the simplex's values is below (default 1e-14).
    pub sd_tolerance: f64,
}

impl Default for NelderMeadSettings {
    fn default() -> Self {
        NelderMeadSettings {
            simplex_size: 0.3,
            sd_tolerance: 1e-14,
        }
    }
}

impl NelderMeadSettings {
    fn validate(&self) -> Result<(), SettingsError> {
        positive("nelder_mead", "simplex_size", self.simplex_size)?;
        positive("nelder_mead", "sd_tolerance", self.sd_tolerance)
    }
}

/// Differential evolution, current-to-pbest/1/bin with dithered F.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct DeSettings {
    /// Population (0, default: 10 per variable, between 30 and 200; at least 4).
    pub population: usize,
    /// Crossover rate CR (default 0.9).
    pub cr: f64,
    /// F is drawn uniformly from [f_min, f_max) per trial (defaults 0.4 and 0.9).
    pub f_min: f64,
    /// Upper end of F.
    pub f_max: f64,
    /// Share of the population pbest is drawn from (default 0.1; at least two members).
    pub pbest: f64,
}

impl Default for DeSettings {
    fn default() -> Self {
        DeSettings {
            population: 0,
            cr: 0.9,
            f_min: 0.4,
            f_max: 0.9,
            pbest: 0.1,
        }
    }
}

impl DeSettings {
    fn validate(&self) -> Result<(), SettingsError> {
        unit("de", "cr", self.cr)?;
        positive("de", "f_min", self.f_min)?;
        check(
            self.f_max.is_finite() && self.f_max > self.f_min,
            "de",
            "f_max",
            format!(
                "must be finite and above f_min = {}, got {}",
                self.f_min, self.f_max
            ),
        )?;
        check(
            self.pbest > 0.0 && self.pbest <= 1.0,
            "de",
            "pbest",
            format!("must lie in (0, 1], got {}", self.pbest),
        )
    }
}

/// Particle swarm (argmin); factors left unset keep argmin's defaults (inertia 1/(2 ln 2),
/// cognitive and social 1/2 + ln 2).
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct PsoSettings {
    /// Particles (0, default: 10 per variable, between 30 and 200; at least 4).
    pub particles: usize,
    /// Inertia weight.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub inertia: Option<f64>,
    /// Attraction to a particle's own best.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cognitive: Option<f64>,
    /// Attraction to the swarm's best.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub social: Option<f64>,
}

impl PsoSettings {
    fn validate(&self) -> Result<(), SettingsError> {
        for (key, v) in [
            ("inertia", self.inertia),
            ("cognitive", self.cognitive),
            ("social", self.social),
        ] {
            if let Some(v) = v {
                check(
                    v.is_finite() && v >= 0.0,
                    "pso",
                    key,
                    format!("must be finite and non-negative, got {v}"),
                )?;
            }
        }
        Ok(())
    }
}

/// CMA-ES with IPOP restarts, in coordinates scaled to the unit box.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct CmaesSettings {
    /// Offspring per generation of the first run (0, default: 4 + floor(3 ln n); at least
    /// 4); each restart doubles it.
    pub population: usize,
    /// Initial step size sigma in the unit box (default 0.3).
    pub sigma0: f64,
}

impl Default for CmaesSettings {
    fn default() -> Self {
        CmaesSettings {
            population: 0,
            sigma0: 0.3,
        }
    }
}

impl CmaesSettings {
    fn validate(&self) -> Result<(), SettingsError> {
        positive("cmaes", "sigma0", self.sigma0)
    }
}
