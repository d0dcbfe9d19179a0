//! Error types of the library, one enum per subsystem.

use std::path::PathBuf;
use thiserror::Error;

/// The part of a mechanism description an error is about, in the library's terms.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Part {
    /// The points as a whole.
    Points,
    /// The point of this name.
    Point(String),
    /// The bodies as a whole.
    Bodies,
    /// The body of this name.
    Body(String),
    /// The driver as a whole.
    Driver,
    /// The driven segment.
    DriverSegment,
    /// The driven body.
    DriverBody,
    /// The body the driven body rotates relative to.
    DriverReference,
    /// The linear actuator's two points.
    DriverDistance,
    /// The sliding point whose travel is the input.
    DriverSlide,
    /// Sliding pair k (0-based, in the order given).
    Slide(usize),
}

impl std::fmt::Display for Part {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Part::Points => write!(f, "points"),
            Part::Point(name) => write!(f, "point \"{}\"", name.escape_debug()),
            Part::Bodies => write!(f, "bodies"),
            Part::Body(name) => write!(f, "body \"{}\"", name.escape_debug()),
            Part::Driver => write!(f, "driver"),
            Part::DriverSegment => write!(f, "driven segment"),
            Part::DriverBody => write!(f, "driven body"),
            Part::DriverReference => write!(f, "driver's reference body"),
            Part::DriverDistance => write!(f, "driving actuator"),
            Part::DriverSlide => write!(f, "driving slide"),
            Part::Slide(k) => write!(f, "slide {}", k + 1),
        }
    }
}

/// A mechanism description that does not make a mechanism of one degree of freedom.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum MechanismError {
    /// A part of the description that is wrong.
    #[error("{part}: {message}")]
    Invalid {
        /// The point, body or driver entry at fault.
        part: Part,
        /// What is wrong with it.
        message: String,
    },
    /// The mechanism does not have exactly one degree of freedom.
    #[error(
        "the mechanism has {dof} degree(s) of freedom ({coordinates} moving coordinates, {}); it must have exactly 1",
        equation_count(*equations, *sliding)
    )]
    Mobility {
        /// Degrees of freedom: coordinates less equations.
        dof: i64,
        /// Moving coordinates (two per moving point).
        coordinates: usize,
        /// Rigid-body and sliding equations.
        equations: usize,
        /// Of them, the sliding pairs' equations.
        sliding: usize,
    },
}

/// `7 rigid-body equations`, or with slides `6 rigid-body and 1 sliding equations`.
fn equation_count(equations: usize, sliding: usize) -> String {
    if sliding == 0 {
        format!("{equations} rigid-body equations")
    } else {
        format!(
            "{} rigid-body and {sliding} sliding equations",
            equations - sliding
        )
    }
}

/// The part of a synthesis problem an error is about, in the builder's terms
/// ([`crate::synthesis::builder::SynthesisBuilder`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SynthesisPart {
    /// The free coordinates as a whole.
    FreeList,
    /// The free coordinate or point at this position of the list (0-based).
    Free(usize),
    /// The default bounds.
    Bounds,
    /// The bounds of this coordinate or point.
    BoundsFor(String),
    /// The initial coordinates of this point.
    Point(String),
    /// The targets as a whole.
    Targets,
    /// The target at this position (0-based).
    Target(usize),
    /// The setting of this name (`length_scale`, `grashof`, `pivot_region.x`, ...).
    Setting(&'static str),
}

impl std::fmt::Display for SynthesisPart {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SynthesisPart::FreeList => write!(f, "free coordinates"),
            SynthesisPart::Free(k) => write!(f, "free coordinate {}", k + 1),
            SynthesisPart::Bounds => write!(f, "bounds"),
            SynthesisPart::BoundsFor(n) => write!(f, "bounds of \"{}\"", n.escape_debug()),
            SynthesisPart::Point(n) => write!(f, "point \"{}\"", n.escape_debug()),
            SynthesisPart::Targets => write!(f, "targets"),
            SynthesisPart::Target(t) => write!(f, "target {}", t + 1),
            SynthesisPart::Setting(s) => write!(f, "{s}"),
        }
    }
}

/// A synthesis problem that the builder cannot accept.
#[derive(Debug, Error, Clone, PartialEq)]
#[error("{part}: {message}")]
pub struct SynthesisError {
    /// The entry at fault.
    pub part: SynthesisPart,
    /// What is wrong with it.
    pub message: String,
}

/// A problem file that cannot be read, parsed or understood. Every variant names the file and,
/// where there is one, the entry (`[bodies].link3`, `[driver].segment`, ...).
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ProblemError {
    /// The file cannot be read.
    #[error("{}: cannot read: {message}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's reason.
        message: String,
    },
    /// TOML syntax or type error; the message carries line and column.
    #[error("{}: {message}", path.display())]
    Syntax {
        /// The file.
        path: PathBuf,
        /// The parser's message, with line and column.
        message: String,
    },
    /// An entry whose value is wrong.
    #[error("{}: {entry}: {message}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// The entry, such as `[bodies].link3`.
        entry: String,
        /// What is wrong with it.
        message: String,
    },
    /// The file's points and bodies do not make a mechanism of one degree of freedom.
    #[error("{}: [bodies]: {source}", path.display())]
    Mobility {
        /// The file.
        path: PathBuf,
        /// The mechanism's error ([`MechanismError::Mobility`]).
        #[source]
        source: MechanismError,
    },
}

impl ProblemError {
    /// A mechanism error, told of the file it came from: its part as the file's entry
    /// (`[bodies].link3`).
    pub fn from_mechanism(path: &std::path::Path, e: MechanismError) -> Self {
        match e {
            MechanismError::Invalid { part, message } => ProblemError::Invalid {
                path: path.to_path_buf(),
                entry: file_entry(&part),
                message,
            },
            source @ MechanismError::Mobility { .. } => ProblemError::Mobility {
                path: path.to_path_buf(),
                source,
            },
        }
    }

    /// A synthesis error, told of the file it came from: its part as the file's entry
    /// (`[synthesis].free[2]`, `[[synthesis.target]] 1`).
    pub fn from_synthesis(path: &std::path::Path, e: SynthesisError) -> Self {
        let entry = match &e.part {
            SynthesisPart::FreeList => "[synthesis].free".to_string(),
            SynthesisPart::Free(k) => format!("[synthesis].free[{}]", k + 1),
            SynthesisPart::Bounds => "[synthesis].bounds".into(),
            SynthesisPart::BoundsFor(key) => format!("[synthesis].bounds_for.\"{key}\""),
            SynthesisPart::Point(n) => file_entry(&Part::Point(n.clone())),
            SynthesisPart::Targets => "[synthesis].target".into(),
            SynthesisPart::Target(t) => format!("[[synthesis.target]] {}", t + 1),
            SynthesisPart::Setting(s) => format!("[synthesis].{s}"),
        };
        ProblemError::Invalid {
            path: path.to_path_buf(),
            entry,
            message: e.message,
        }
    }

    /// Shorthand for [`ProblemError::Invalid`].
    pub fn invalid(
        path: &std::path::Path,
        entry: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        ProblemError::Invalid {
            path: path.to_path_buf(),
            entry: entry.into(),
            message: message.into(),
        }
    }
}

/// The problem file's entry of a part of the mechanism (`[points].A`, `[driver].segment`).
fn file_entry(part: &Part) -> String {
    // A name with a control character is shown escaped, so that the message stays one line.
    let name = |n: &str| {
        if n.chars().any(char::is_control) {
            n.escape_debug().to_string()
        } else {
            n.to_string()
        }
    };
    match part {
        Part::Points => "[points]".into(),
        Part::Point(n) => format!("[points].{}", name(n)),
        Part::Bodies => "[bodies]".into(),
        Part::Body(n) => format!("[bodies].{}", name(n)),
        Part::Driver => "[driver]".into(),
        Part::DriverSegment => "[driver].segment".into(),
        Part::DriverBody => "[driver].body".into(),
        Part::DriverReference => "[driver].relative_to".into(),
        Part::DriverDistance => "[driver].distance".into(),
        Part::DriverSlide => "[driver].slide".into(),
        Part::Slide(k) => format!("[[slides]] {}", k + 1),
    }
}

/// `v` rounded to `digits` significant digits (a measured offset shown without rounding
/// noise: `0.3`, not `0.30000000000000004`).
pub fn significant(v: f64, digits: i32) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let scale = 10f64.powi(digits - 1 - v.abs().log10().floor() as i32);
    if !scale.is_finite() || scale == 0.0 {
        return v;
    }
    (v * scale).round() / scale
}

/// A number as a message shows it: as written for magnitudes from 1e-4 to 1e9 (`20`, `0.5`),
/// in exponent form beyond (`1e308`, `1e-320`), `NaN` and `inf` as such.
pub fn number(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 || !a.is_finite() || (1e-4..1e9).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// The message for an unknown name: `unknown point "P3"`, then the nearest known names when
/// they are close (`did you mean "P1" or "P2"?`: by Damerau-Levenshtein distance ignoring case,
/// at most one edit per four characters, at least one for names of two or more) or, when there
/// are few, the known names.
pub fn unknown_name<'a>(
    kind: &str,
    name: &str,
    known: impl IntoIterator<Item = &'a str>,
) -> String {
    let known: Vec<&str> = known.into_iter().collect();
    let len = name.chars().count();
    let threshold = if len <= 1 { 0 } else { 1.max(len / 4) };
    let quote = |k: &&str| format!("\"{k}\"");
    let mut text = format!("unknown {kind} \"{}\"", name.escape_debug());
    let near = nearest(name, &known, threshold);
    if !near.is_empty() {
        let near: Vec<String> = near.iter().take(3).map(quote).collect();
        text.push_str(&format!("; did you mean {}?", near.join(" or ")));
    } else if !known.is_empty() && known.len() <= 12 {
        let list: Vec<String> = known.iter().map(quote).collect();
        let kinds = match kind.strip_suffix('y') {
            Some(stem) => format!("{stem}ies"),
            None => format!("{kind}s"),
        };
        text.push_str(&format!(" (the {kinds} are {})", list.join(", ")));
    }
    text
}

/// The known names nearest to `name` by Damerau-Levenshtein distance ignoring case, in their
/// order, when that distance is at most `threshold` (none otherwise).
pub(crate) fn nearest<'a>(name: &str, known: &[&'a str], threshold: usize) -> Vec<&'a str> {
    let lower = name.to_lowercase();
    let distances: Vec<usize> = known
        .iter()
        .map(|k| strsim::damerau_levenshtein(&lower, &k.to_lowercase()))
        .collect();
    let best = distances.iter().copied().min().unwrap_or(usize::MAX);
    if best > threshold {
        return Vec::new();
    }
    known
        .iter()
        .zip(&distances)
        .filter(|(_, &d)| d == best)
        .map(|(k, _)| *k)
        .collect()
}

/// The most characters of a line of an error message: a message echoes what a file gives
/// (names, values), which may be of any length.
pub const MAX_MESSAGE_LINE: usize = 500;

/// The most lines of an error message.
pub const MAX_MESSAGE_LINES: usize = 40;

/// `message` as the program and the Python package show it: a line longer than
/// [`MAX_MESSAGE_LINE`] characters cut, with an ellipsis and the count of what was left out,
/// and at most [`MAX_MESSAGE_LINES`] lines.
pub fn bounded(message: &str) -> String {
    let lines: Vec<String> = message
        .lines()
        .map(|line| {
            let n = line.chars().count();
            if n <= MAX_MESSAGE_LINE {
                line.to_string()
            } else {
                let head: String = line.chars().take(MAX_MESSAGE_LINE).collect();
                format!("{head}... ({} more characters)", n - MAX_MESSAGE_LINE)
            }
        })
        .collect();
    if lines.len() > MAX_MESSAGE_LINES {
        format!(
            "{}\n... ({} more lines)",
            lines[..MAX_MESSAGE_LINES].join("\n"),
            lines.len() - MAX_MESSAGE_LINES
        )
    } else {
        lines.join("\n")
    }
}

#[cfg(test)]
mod tests {
    use super::unknown_name;

    #[test]
    fn unknown_names_get_the_nearest_known_ones_or_the_list() {
        let known = ["A", "B", "P1", "P2", "shank", "thigh"];
        assert_eq!(
            unknown_name("body", "Shnak", known),
            "unknown body \"Shnak\"; did you mean \"shank\"?"
        );
        assert_eq!(
            unknown_name("point", "p3", known),
            "unknown point \"p3\"; did you mean \"P1\" or \"P2\"?"
        );
        assert_eq!(
            unknown_name("point", "a", known),
            "unknown point \"a\"; did you mean \"A\"?"
        );
        assert_eq!(
            unknown_name("point", "Q", ["A", "B7"]),
            "unknown point \"Q\" (the points are \"A\", \"B7\")"
        );
        assert_eq!(unknown_name("point", "a\nb", []), "unknown point \"a\\nb\"");
        assert_eq!(
            unknown_name("body", "rod", ["link1", "link2"]),
            "unknown body \"rod\" (the bodies are \"link1\", \"link2\")"
        );
    }

    #[test]
    fn numbers_in_messages_are_readable() {
        use super::number;
        assert_eq!(number(20.0), "20");
        assert_eq!(number(-0.5), "-0.5");
        assert_eq!(number(1e308), "1e308");
        assert_eq!(number(1e-320), "1e-320");
        assert_eq!(number(f64::NAN), "NaN");
        assert_eq!(number(f64::NEG_INFINITY), "-inf");
    }
}
