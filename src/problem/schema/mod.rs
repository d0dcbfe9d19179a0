//! The TOML schema of a problem file (serde; unknown keys rejected): syntax and types only.
//! What the entries mean is checked where they are turned into a mechanism, an analysis
//! request or a synthesis problem (the sibling modules of [`crate::problem`]).

pub mod synthesis;

use indexmap::IndexMap;
use serde::{Deserialize, Serialize};

pub use synthesis::{FollowsSpec, Reference, Region, SynthesisSpec, TargetSpec, Timing, Units};

/// The whole problem file.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ProblemFile {
    /// Free text shown in reports.
    #[serde(default)]
    pub title: String,
    /// The unit of length of the coordinates (`"mm"`), shown with every length reported.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub units: Option<String>,
    /// Named points with their initial coordinates, in file order.
    pub points: IndexMap<String, PointSpec>,
    /// Named rigid bodies, each a list of point names, in file order.
    pub bodies: IndexMap<String, Vec<String>>,
    /// Sliding pairs (pin in slot), in file order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub slides: Vec<SlideSpec>,
    /// The single input of the mechanism.
    pub driver: DriverSpec,
    /// Input range and requested instant centres.
    #[serde(default)]
    pub analysis: AnalysisSpec,
    /// Optional synthesis job (see [`crate::synthesis`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub synthesis: Option<SynthesisSpec>,
}

/// A point: initial coordinates and whether it is fixed to the ground.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PointSpec {
    /// Initial x.
    pub x: f64,
    /// Initial y.
    pub y: f64,
    #[serde(default, skip_serializing_if = "is_false")]
    /// Whether the point is fixed to the ground (default false).
    pub fixed: bool,
}

/// A sliding pair: `point` moves along the line through the two points `on` (of the body
/// that carries the guide) and turns freely about it.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SlideSpec {
    /// The sliding point.
    pub point: String,
    /// Two points of the guide's body: the line the point keeps to.
    pub on: Vec<String>,
    /// `"pin-in-slot"` (the default: the point turns freely on the line) or `"prismatic"`
    /// (the one body that holds the point keeps its angle to the guide).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<String>,
    /// The travel allowed, [min, max] along the guide from the initial position (the
    /// file's length unit, positive towards the second guide point).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub travel: Option<[f64; 2]>,
    /// For a prismatic pair, the body that keeps its angle to the guide (needed where the
    /// point belongs to more than one body).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slider: Option<String>,
}

fn is_false(b: &bool) -> bool {
    !*b
}

/// The driver: `segment = ["P", "Q"]` (absolute rotation of the segment P->Q),
/// `body = "b", relative_to = "r"` (rotation of body b relative to body r),
/// `distance = ["F", "R"]` (a linear actuator: the change of the distance F-R) or
/// `slide = "P"` (the travel of P along its guide).
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DriverSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// Two point names: the segment whose absolute rotation is the input.
    pub segment: Option<Vec<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// The driven body.
    pub body: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// The body it turns against.
    pub relative_to: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// Two point names of different bodies: a linear actuator between them.
    pub distance: Option<Vec<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// A sliding point: its travel along its guide is the input.
    pub slide: Option<String>,
}

/// `[analysis]`: the input values to sweep and the centres to report.
#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AnalysisSpec {
    /// Input values in degrees for an angle driver (default -180 to 180 in steps of 1);
    /// phi = 0 is the initial configuration.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phi_deg: Option<PhiSpec>,
    /// Input values in the file's length unit for a length driver (an actuator's extension
    /// or a slide's travel); 0 is the initial configuration.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub input: Option<PhiSpec>,
    /// Requested centres: `[body, relative_to]` pairs or `{ body, relative_to, frame }`.
    #[serde(default)]
    pub icr: Vec<IcrSpec>,
    /// Input speed, rad/s: velocities and accelerations in time instead of per unit input.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub input_speed: Option<f64>,
    /// Input acceleration, rad/s^2 (with `input_speed`; default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub input_acceleration: Option<f64>,
    /// A point that should move on a straight line over a window of the inputs:
    /// `{ point = "C", from = 0.0, to = 180.0 }` (the inputs as `phi_deg` or `input` give
    /// them); `analyze` reports its deviation from the least-squares line.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub straight_line: Option<StraightLineSpec>,
}

/// `[analysis] straight_line = { point, from, to }`.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StraightLineSpec {
    /// The moving point.
    pub point: String,
    /// The window's first input (degrees, or the length unit of a length driver).
    pub from: f64,
    /// The window's last input.
    pub to: f64,
}

/// One requested centre.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(
    untagged,
    expecting = "a centre `[body, relative_to]` or `{ body = .., relative_to = .., frame = .. }`"
)]
pub enum IcrSpec {
    /// `[body, relative_to]`, in the ground's frame.
    Pair(Vec<String>),
    /// `{ body, relative_to, frame }`: expressed in `frame`'s coordinates as it stood at the
    /// initial pose (frame = body: the moving centrode).
    Table(IcrTable),
}

/// `{ body, relative_to, frame }`.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct IcrTable {
    /// The moving body.
    pub body: String,
    /// The body it moves relative to.
    pub relative_to: String,
    /// The body whose frame the centre is expressed in (default: the ground).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame: Option<String>,
}

/// The angle inputs swept when `[analysis]` gives none: -180 to 180 degrees in steps of 1.
pub fn default_phi() -> PhiSpec {
    PhiSpec::Range(RangeSpec {
        from: -180.0,
        to: 180.0,
        step: 1.0,
    })
}

/// Input values: a range `{ from, to, step }` or an explicit list.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(
    untagged,
    expecting = "a range `{ from = .., to = .., step = .. }` or a list of angles in degrees"
)]
pub enum PhiSpec {
    /// Explicit values, degrees.
    List(Vec<f64>),
    /// A range, degrees.
    Range(RangeSpec),
}

/// `{ from, to, step }`, both ends included when `to - from` is a whole number of steps.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RangeSpec {
    /// First value.
    pub from: f64,
    /// Last value (included when a whole number of steps away).
    pub to: f64,
    /// Step, with the sign of `to - from`.
    pub step: f64,
}

/// Largest number of input values a range may expand to.
pub const MAX_INPUTS: usize = 10_000_000;

pub use crate::kinematics::builder::MAX_INPUT_DEG;

/// The largest input a sweep walks to from the initial pose, in the input's unit, and what
/// it is: [`MAX_INPUT_DEG`] degrees (a thousand turns) for an angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InputLimit<'a> {
    /// The largest magnitude.
    pub max: f64,
    /// The unit shown (`deg`, `mm`).
    pub unit: &'a str,
    /// What the limit is, for the message.
    pub meaning: &'a str,
}

impl InputLimit<'static> {
    /// The limit of an angle input.
    pub const DEGREES: InputLimit<'static> = InputLimit {
        max: MAX_INPUT_DEG,
        unit: "deg",
        meaning: "a thousand turns",
    };
}

/// Checks that an input value is finite and within its limit.
fn input_in_range(what: &str, v: f64, limit: InputLimit) -> Result<(), String> {
    if !v.is_finite() {
        return Err(format!("{what} ({v}) is not finite"));
    }
    if v.abs() > limit.max {
        let unit = |v: String| {
            if limit.unit.is_empty() {
                v
            } else {
                format!("{v} {}", limit.unit)
            }
        };
        return Err(format!(
            "{what} ({}) is beyond {} ({}) from the initial pose",
            unit(format!("{v:e}")),
            unit(crate::error::number(limit.max)),
            limit.meaning
        ));
    }
    Ok(())
}

impl PhiSpec {
    /// The input values in degrees, validated (finite, within [`MAX_INPUT_DEG`], step of the
    /// right sign).
    pub fn values(&self) -> Result<Vec<f64>, String> {
        self.values_within(InputLimit::DEGREES)
    }

    /// The input values, validated against `limit` (finite, step of the right sign).
    pub fn values_within(&self, limit: InputLimit) -> Result<Vec<f64>, String> {
        match self {
            PhiSpec::List(v) => {
                if v.is_empty() {
                    return Err("the list of input values is empty".into());
                }
                for (i, x) in v.iter().enumerate() {
                    input_in_range(&format!("value {}", i + 1), *x, limit)?;
                }
                Ok(v.clone())
            }
            PhiSpec::Range(RangeSpec { from, to, step }) => {
                if !(from.is_finite() && to.is_finite() && step.is_finite()) {
                    return Err(format!(
                        "from = {from}, to = {to}, step = {step}: all must be finite"
                    ));
                }
                input_in_range("from", *from, limit)?;
                input_in_range("to", *to, limit)?;
                if *step == 0.0 {
                    return Err("step is zero".into());
                }
                // Consecutive values must differ in floating point (and by more than the
                // rounding of the values themselves).
                if step.abs() <= 1e-9 * from.abs().max(to.abs()) {
                    return Err(format!(
                        "step = {step} is too small for values near {}: consecutive inputs would not be distinct",
                        from.abs().max(to.abs())
                    ));
                }
                let span = to - from;
                if span != 0.0 && span.signum() != step.signum() {
                    return Err(format!(
                        "step = {step} goes away from `to` (from = {from}, to = {to})"
                    ));
                }
                let n = crate::analysis::range_steps(*from, *to, *step);
                if n >= MAX_INPUTS as f64 {
                    return Err(format!("the range has more than {MAX_INPUTS} values"));
                }
                Ok((0..=n as usize).map(|k| from + k as f64 * step).collect())
            }
        }
    }
}
