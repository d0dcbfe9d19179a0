//! The `[synthesis]` section of a problem file (serde; unknown keys rejected).
//!
//! ```toml
//! [synthesis]
//! free = ["A", "B", "P1", "P2"]      # whole points, or single coordinates such as "B.x"
//! bounds = [-60.0, 60.0]             # default bounds of every free coordinate
//! bounds_for = { "B.y" = [-20.0, 20.0] }   # bounds of one coordinate or one point
//! penalty_weight = 1.0               # weight of the assembly-failure penalty 1/2|Phi|^2
//! far_distance = 100.0               # bound R of the smooth distance of a centre
//! tolerance = 1e-2                   # objective counted as success (compare)
//! min_link_length = 10.0             # optional constraints ...
//! max_link_length = 200.0
//! min_ternary_angle_deg = 15.0
//! pivot_region = { x = [-60.0, 60.0], y = [-60.0, 60.0] }
//! transmission_angle_deg = [30.0, 150.0]
//! assemble_over = [-130.0, 10.0]    # the input must turn through this range (degrees)
//! grashof = "crank-rocker"           # or "double-crank", "double-rocker"
//!
//! [[synthesis.target]]
//! kind = "icr"                       # or "path" with point = "C"
//! body = "shank"
//! relative_to = "thigh"
//! weight = 1.0
//! file = "knee_centrode.csv"         # beside the problem file; or points = [[x, y, input], ...]
//! columns = ["x_mm", "y_mm", "flexion_deg"]   # x, y and (for prescribed timing) input
//! timing = "prescribed"              # "prescribed" | "offset" | "free" | "none"
//! input_scale = -1.0                 # phi = input_scale * input + input_offset
//! input_offset = 0.0
//! input_units = "deg"                # "deg" | "rad"
//! input_reference = "initial"        # "initial" (phi) | "absolute" (driver angle)
//! ```

use indexmap::IndexMap;
use serde::{Deserialize, Serialize};

/// `[synthesis]`.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SynthesisSpec {
    /// Free initial coordinates: point names (both coordinates) or `"P.x"` / `"P.y"`.
    pub free: Vec<String>,
    /// Default bounds `[lo, hi]` of every free coordinate.
    pub bounds: [f64; 2],
    /// Bounds of single coordinates (`"P.x"`) or whole points (`"P"`).
    #[serde(default, skip_serializing_if = "IndexMap::is_empty")]
    pub bounds_for: IndexMap<String, [f64; 2]>,
    /// Weight mu of the assembly-failure penalty mu * 1/2 |Phi|^2.
    #[serde(default = "one")]
    pub penalty_weight: f64,
    /// Bound R of the smooth distance of a centre target (default: 10 length scales).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub far_distance: Option<f64>,
    /// Largest step, in degrees of the input, between the samples of the motion between
    /// consecutive target inputs, where the design must assemble on its branch and hold the
    /// pose conditions (the transmission window, the dyads' clearance) as at the target
    /// inputs; 0 checks the target inputs alone (default 2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motion_step_deg: Option<f64>,
    /// Smallest clearance of every dyad of the mechanism from its singular configuration (its
    /// two links aligned: a limit position, or a change point where branches cross), in units
    /// of length, at every target input; 0 turns it off (default: 0.01 of the length scale).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub singular_margin: Option<f64>,
    /// The length scale L of the objective: the assembly penalty is mu (1/2 |Phi|^2) / L^2,
    /// and L sets the defaults of `far_distance` and `angle_length` and the feasibility
    /// tolerance 1e-9 L (default: the size of the design as written, the largest distance
    /// of a point from the points' centroid). `best.toml` writes the L its run used, so
    /// that it re-evaluates to the same objective.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length_scale: Option<f64>,
    /// Objective value counted as a success in comparisons.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// Shortest distance allowed between two points of a body.
    pub min_link_length: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// Longest distance allowed between two points of a body.
    pub max_link_length: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// Shortest distance allowed between any two points of a body that the design moves.
    pub min_separation: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// Smallest interior angle of a body of three or more points, degrees.
    pub min_ternary_angle_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// Box the fixed pivots must stay in.
    pub pivot_region: Option<Region>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// Window [min, max] of the transmission angles at every target input, degrees.
    pub transmission_angle_deg: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// A linear actuator between two points of different bodies whose length must stay in
    /// `length = [min, max]` at every target input: `{ between = ["F", "R"], length = [..] }`.
    pub actuator: Option<ActuatorSpec>,
    /// The input phi must turn through [from, to] (degrees) on the branch of the initial pose.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub assemble_over: Option<[f64; 2]>,
    /// Grashof class of the four-bar loop with the ground: `"crank-rocker"` (the driven link
    /// at the ground turns fully), `"double-crank"` or `"double-rocker"`.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "requirable_grashof"
    )]
    pub grashof: Option<crate::kinematics::Grashof>,
    /// Weight of the constraint penalty rho * max(0, g)^2 used by unconstrained optimizers.
    #[serde(default = "constraint_weight")]
    pub constraint_weight: f64,
    /// Targets, at least one.
    pub target: Vec<TargetSpec>,
    /// Settings of the optimizers (`[synthesis.optimizer.de] cr = 0.9`, ...); the documented
    /// defaults where absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub optimizer: Option<crate::optim::Settings>,
}

fn one() -> f64 {
    1.0
}

fn constraint_weight() -> f64 {
    1e3
}

/// A rectangle `{ x = [lo, hi], y = [lo, hi] }`.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Region {
    /// x range [lo, hi].
    pub x: [f64; 2],
    /// y range [lo, hi].
    pub y: [f64; 2],
}

/// How target points are matched to inputs.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Timing {
    /// Each point carries its input value.
    Prescribed,
    /// Inputs are prescribed up to a free common offset (or equal steps from a free start).
    Offset,
    /// Each point's input is a design variable, kept in order.
    Free,
    /// Distance to the nearest point of the swept trajectory.
    None,
}

/// Units of target input values.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Units {
    /// Degrees.
    Deg,
    /// Radians.
    Rad,
}

/// What a target input value measures.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Reference {
    /// phi itself: the rotation from the initial pose.
    Initial,
    /// The driver's angle: of the segment from the x axis, or of the body relative to the
    /// other body's base direction; phi = angle - initial angle.
    Absolute,
}

/// [`TargetSpec`] with the keys every kind has.
macro_rules! target_spec {
    ({ $( $(#[$cm:meta])* $cf:ident : $ct:ty, )* }) => {
        /// One `[[synthesis.target]]`: what it follows (`kind` and its keys) and the keys of
        /// every kind.
        #[derive(Debug, Clone, Serialize, PartialEq)]
        pub struct TargetSpec {
            /// What the target follows.
            #[serde(flatten)]
            pub follows: FollowsSpec,
            $( $(#[$cm])* pub $cf: $ct, )*
        }
    };
}

/// The flat table of one kind: its own keys and those every kind has, unknown keys rejected.
macro_rules! flat_table {
    (
        $variant:ident / $flat:ident { $( $(#[$fm:meta])* $f:ident : $t:ty, )* }
        { $( $(#[$cm:meta])* $cf:ident : $ct:ty, )* }
    ) => {
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct $flat {
            $( $(#[$fm])* $f: $t, )*
            $( $(#[$cm])* $cf: $ct, )*
        }

        impl From<$flat> for TargetSpec {
            fn from(v: $flat) -> Self {
                TargetSpec {
                    follows: FollowsSpec::$variant { $( $f: v.$f, )* },
                    $( $cf: v.$cf, )*
                }
            }
        }
    };
}

/// Declares the target kinds: [`FollowsSpec`] (one variant per kind, with its own keys),
/// [`TargetSpec`] (the follows part and the keys every kind has) and, per kind, a flat table
/// of all its keys that serde reads with unknown keys rejected, so that a key of another kind
/// is named as unknown in this one, with the keys it allows.
macro_rules! target_kinds {
    (
        common $common:tt
        $( $(#[$vm:meta])* $kind:literal => $variant:ident / $flat:ident {
            $( $(#[$fm:meta])* $f:ident : $t:ty, )*
        } )*
    ) => {
        /// What a target follows, tagged by `kind`.
        #[derive(Debug, Clone, Serialize, PartialEq)]
        #[serde(tag = "kind")]
        pub enum FollowsSpec {
            $(
                $(#[$vm])*
                #[serde(rename = $kind)]
                $variant {
                    $( $(#[$fm])* $f: $t, )*
                },
            )*
        }

        impl FollowsSpec {
            /// The kind's name in the file.
            pub fn kind(&self) -> &'static str {
                match self {
                    $( FollowsSpec::$variant { .. } => $kind, )*
                }
            }
        }

        target_spec!($common);

        $( flat_table!($variant / $flat { $( $(#[$fm])* $f: $t, )* } $common); )*

        impl<'de> Deserialize<'de> for TargetSpec {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                struct Table;
                impl<'de> serde::de::Visitor<'de> for Table {
                    type Value = TargetSpec;
                    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                        f.write_str("a target table")
                    }
                    // The table is read here, within the parser's visit of it, so that an
                    // error carries the line of its `[[synthesis.target]]`.
                    fn visit_map<A: serde::de::MapAccess<'de>>(
                        self,
                        mut map: A,
                    ) -> Result<TargetSpec, A::Error> {
                        use serde::de::Error;
                        // `kind` read as its own enum, so that an unknown kind is shown
                        // where it is written.
                        #[derive(Deserialize)]
                        enum Kind {
                            $( #[serde(rename = $kind)] $variant, )*
                        }
                        let mut table = toml::Table::new();
                        let mut kind = None;
                        while let Some(key) = map.next_key::<String>()? {
                            if key == "kind" {
                                kind = Some(map.next_value::<Kind>()?);
                            } else {
                                let value: toml::Value = map.next_value()?;
                                table.insert(key, value);
                            }
                        }
                        let Some(tag) = kind else {
                            return Err(A::Error::missing_field("kind"));
                        };
                        let kind = match tag {
                            $( Kind::$variant => $kind, )*
                        };
                        let value = toml::Value::Table(table);
                        let a = if kind.starts_with(['a', 'e', 'i', 'o', 'u']) { "an" } else { "a" };
                        // The message, and the key it is about, with the kind.
                        let told = |e: toml::de::Error| {
                            let key = e.to_string().lines().skip(1).find_map(|l| {
                                l.trim().strip_prefix("in ").map(str::to_string)
                            });
                            A::Error::custom(match key {
                                Some(key) => format!("{a} {kind} target: {} in {key}", e.message()),
                                None => format!("{a} {kind} target: {}", e.message()),
                            })
                        };
                        match tag {
                            $( Kind::$variant => value.try_into::<$flat>().map(TargetSpec::from).map_err(told), )*
                        }
                    }
                }
                d.deserialize_map(Table)
            }
        }
    };
}

target_kinds! {
    common {
        #[serde(default = "one")]
        /// Weight w of the target's terms (default 1).
        weight: f64,
        /// CSV file beside the problem file.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        file: Option<String>,
        /// Column names `[x, y]` or `[x, y, input]` in `file` (default: the first two or three).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        columns: Option<Vec<String>>,
        /// Inline points `[x, y]` or `[x, y, input]`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        points: Option<Vec<Vec<f64>>>,
        /// How points are matched to inputs.
        timing: Timing,
        #[serde(default = "one")]
        /// phi = input_scale * input + input_offset (default 1).
        input_scale: f64,
        #[serde(default)]
        /// Offset of the input map (default 0).
        input_offset: f64,
        #[serde(default = "deg")]
        /// Units of the input values (default degrees).
        input_units: Units,
        #[serde(default = "initial")]
        /// What the input values measure (default `initial`).
        input_reference: Reference,
        /// Offset timing without an input column: the step between consecutive points.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        input_step: Option<f64>,
        /// Bounds of the free offset or start (in `input_units`, in the `input_reference`
        /// sense).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        offset_bounds: Option<[f64; 2]>,
        /// Offset timing: the offset of the design as written (in `input_units`, in the sense
        /// of `offset_bounds`; default 0). `best.toml` writes the optimized offset here.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        offset: Option<f64>,
        /// Free timing: largest input step between consecutive points (in `input_units`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        max_input_step: Option<f64>,
        /// Timing `none`: the input range swept, `[from, to, step]` in `input_units` of phi.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        sweep: Option<[f64; 3]>,
    }
    /// The instant centre of `body` relative to `relative_to` (in `frame`'s coordinates).
    "icr" => Icr / IcrTable {
        /// The body whose centre is followed.
        body: String,
        /// The body it is relative to.
        relative_to: String,
        /// The body whose frame the centre is given in (default: the ground).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        frame: Option<String>,
    }
    /// The path of `point`.
    "path" => Path / PathTable {
        /// The moving point followed.
        point: String,
    }
    /// Motion generation: the position of `point` and the direction of `segment`.
    "pose" => Pose / PoseTable {
        /// The moving point followed.
        point: String,
        /// Two points of one body whose direction (from the x axis) is followed.
        segment: [String; 2],
        /// The length (problem units) that weighs the angle error (default: the
        /// mechanism's length scale).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        angle_length: Option<f64>,
    }
    /// Function generation: the rotation of `segment` from its initial pose.
    "angle" => Angle / AngleTable {
        /// Two points of one body whose rotation is followed.
        segment: [String; 2],
        /// The length (problem units) that weighs the angle error (default: the
        /// mechanism's length scale).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        angle_length: Option<f64>,
    }
}

impl FollowsSpec {
    /// Values per target row before its input: x, y (icr, path), x, y, angle (pose) or the
    /// angle alone.
    pub fn values(&self) -> usize {
        match self {
            FollowsSpec::Icr { .. } | FollowsSpec::Path { .. } => 2,
            FollowsSpec::Pose { .. } => 3,
            FollowsSpec::Angle { .. } => 1,
        }
    }
}

fn deg() -> Units {
    Units::Deg
}

fn initial() -> Reference {
    Reference::Initial
}

/// A Grashof class a design can be held to, by its name in the file.
fn requirable_grashof<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> Result<Option<crate::kinematics::Grashof>, D::Error> {
    use crate::kinematics::Grashof;
    let name = String::deserialize(d)?;
    [
        Grashof::CrankRocker,
        Grashof::DoubleCrank,
        Grashof::DoubleRocker,
    ]
    .into_iter()
    .find(|g| g.name() == name)
    .map(Some)
    .ok_or_else(|| {
        serde::de::Error::custom(format!(
            "unknown class \"{name}\" (choose crank-rocker, double-crank or double-rocker)"
        ))
    })
}

/// `actuator = { between = ["F", "R"], length = [min, max] }`.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ActuatorSpec {
    /// Its two mounting points.
    pub between: [String; 2],
    /// Its shortest and longest length, in the file's unit.
    pub length: [f64; 2],
}
