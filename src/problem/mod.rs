//! Problem files: reading, the TOML [`schema`], and turning each section into the library's
//! objects, with errors that name the file and the entry.
//!
//! - `[points]`, `[bodies]`, `[driver]` -> a [`Mechanism`] ([`Problem::mechanism`]);
//! - `[analysis]` -> an [`AnalysisRequest`] ([`Problem::analysis_request`]);
//! - `[synthesis]` -> a [`SynthesisProblem`] ([`Problem::synthesis`]), with the optimizer
//!   settings of `[synthesis.optimizer]` ([`Problem::optimizer_settings`]).

mod analysis;
mod design;
mod locate;
mod mechanism;
pub mod schema;
mod synthesis;

use std::path::{Path, PathBuf};

use crate::analysis::AnalysisRequest;
use crate::error::ProblemError;
use crate::kinematics::Mechanism;
use crate::optim::Settings;
use crate::synthesis::{SynthReport, SynthesisProblem};

pub use design::{round_trip, RoundTrip, ROUND_TRIP_STEP_DEG, ROUND_TRIP_TOLERANCE};
pub use schema::{PhiSpec, ProblemFile, RangeSpec};
pub use synthesis::InputMap;

/// The largest problem or target file read, in bytes (16 MiB): far beyond any mechanism's
/// description or measured trajectory, and a bound on what a wrong path (a device, a log)
/// makes a run hold in memory.
pub const MAX_FILE_BYTES: u64 = 16 << 20;

/// The text of the regular file at `path`, at most `limit` bytes, UTF-8; a message of what
/// is wrong otherwise (a directory or device, too large, unreadable, not text).
pub fn read_bounded(path: &Path, limit: u64) -> Result<String, String> {
    use std::io::Read;
    let meta = std::fs::metadata(path).map_err(|e| e.to_string())?;
    if !meta.is_file() {
        return Err("not a regular file".into());
    }
    let too_large = |n: u64| {
        format!(
            "{n} bytes is more than the {} MiB a file may have",
            limit >> 20
        )
    };
    if meta.len() > limit {
        return Err(too_large(meta.len()));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    std::fs::File::open(path)
        .and_then(|f| f.take(limit + 1).read_to_end(&mut bytes))
        .map_err(|e| e.to_string())?;
    if bytes.len() as u64 > limit {
        return Err(too_large(bytes.len() as u64));
    }
    String::from_utf8(bytes)
        .map_err(|e| format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to()))
}

/// A parsed problem file and where it came from (for error messages and relative paths).
#[derive(Debug, Clone)]
pub struct Problem {
    /// The file's path (messages name it; target CSV files are found beside it).
    pub path: PathBuf,
    /// The parsed contents.
    pub file: ProblemFile,
    /// The text it was parsed from (errors name the line of their entry).
    text: String,
}

impl Problem {
    /// The text the problem was parsed from.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// Reads and parses a problem file; syntax errors carry line and column.
    pub fn load(path: &Path) -> Result<Problem, ProblemError> {
        let text = read_bounded(path, MAX_FILE_BYTES).map_err(|message| ProblemError::Io {
            path: path.to_path_buf(),
            message,
        })?;
        Self::parse(path, &text)
    }

    /// Parses problem text; `path` is used for messages and for files named relative to it.
    pub fn parse(path: &Path, text: &str) -> Result<Problem, ProblemError> {
        let file: ProblemFile = toml::from_str(text).map_err(|e| ProblemError::Syntax {
            path: path.to_path_buf(),
            message: syntax_message(&e),
        })?;
        Ok(Problem {
            path: path.to_path_buf(),
            file,
            text: text.to_string(),
        })
    }

    /// Directory of the problem file (target CSV files are found relative to it).
    pub fn dir(&self) -> PathBuf {
        self.path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from("."))
    }

    /// The mechanism of `[points]`, `[bodies]` and `[driver]`, validated.
    pub fn mechanism(&self) -> Result<Mechanism, ProblemError> {
        mechanism::build(self).map_err(|e| self.at_line(e))
    }

    /// What `[analysis]` asks of `mech` (which must be this file's mechanism).
    pub fn analysis_request(&self, mech: &Mechanism) -> Result<AnalysisRequest, ProblemError> {
        analysis::request(self, mech).map_err(|e| self.at_line(e))
    }

    /// Validates the whole file as every command reads it: the mechanism, `[analysis]` and,
    /// where there is one, `[synthesis]` with its target files and `[synthesis.optimizer]`.
    /// Every command (and the Python package) starts with this, so a file one rejects, all
    /// reject with the same message.
    pub fn validate(&self) -> Result<(), ProblemError> {
        let mech = self.mechanism()?;
        self.analysis_request(&mech)?;
        if self.file.synthesis.is_some() {
            self.synthesis()?;
            self.optimizer_settings()?;
        }
        Ok(())
    }

    /// The synthesis problem of `[synthesis]`, validated.
    pub fn synthesis(&self) -> Result<SynthesisProblem, ProblemError> {
        synthesis::build(self).map_err(|e| self.at_line(e))
    }

    /// The input as the file's targets write it (a knee's flexion), where one of them maps
    /// it to phi otherwise than as phi itself in degrees: the first target with an input
    /// map (`input_scale`, `input_offset`, radians or absolute driver angles) or a named
    /// input column. None without `[synthesis]` or where every target gives phi in degrees.
    pub fn input_map(&self) -> Option<InputMap> {
        synthesis::input_map(self)
    }

    /// This file with the points moved to design `z` of `sp` (this file's synthesis problem),
    /// the targets inline, the analysis range covering the inputs the report matched and the
    /// target centres requested: a problem file of the optimized mechanism, as TOML.
    pub fn with_design(
        &self,
        sp: &SynthesisProblem,
        z: &[f64],
        report: &SynthReport,
    ) -> Result<String, toml::ser::Error> {
        design::with_design(self, sp, z, report)
    }

    /// The optimizer settings of `[synthesis.optimizer]` (the documented defaults where the
    /// file is silent), validated.
    pub fn optimizer_settings(&self) -> Result<Settings, ProblemError> {
        synthesis::optimizer_settings(self).map_err(|e| self.at_line(e))
    }

    /// `e` with the line of its entry in this file added (`[bodies].link3 (line 9)`), where
    /// the entry is this file's and the file holds it.
    fn at_line(&self, e: ProblemError) -> ProblemError {
        match e {
            ProblemError::Invalid {
                path,
                entry,
                message,
            } if path == self.path && !entry.contains("(line ") => {
                let entry = match locate::entry_line(&self.text, &entry) {
                    Some(line) => format!("{entry} (line {line})"),
                    None => entry,
                };
                ProblemError::Invalid {
                    path,
                    entry,
                    message,
                }
            }
            e => e,
        }
    }
}

/// The parser's message made plainer: a section missing from the file is named as such
/// (not blamed on line 1, column 1), and an unknown key gets the nearest allowed one.
fn syntax_message(e: &toml::de::Error) -> String {
    let text = e.to_string().trim_end().to_string();
    let message = e.message();
    let at_top = e.span().is_none_or(|s| s.start == 0);
    if let Some(field) = message
        .strip_prefix("missing field `")
        .and_then(|m| m.split('`').next())
    {
        if at_top {
            return format!(
                "the file has no [{field}] section (a problem needs [points], [bodies] and [driver])"
            );
        }
    }
    // "unknown field `k`, expected ..." (after "a path target: " for a target's key).
    if let Some(rest) = message
        .find("unknown field `")
        .map(|i| &message[i + "unknown field `".len()..])
    {
        let mut parts = rest.split('`');
        let key = parts.next().unwrap_or_default();
        // "..., expected one of `a`, `b`" or "expected `a`": the names between backquotes.
        let allowed: Vec<&str> = parts.skip(1).step_by(2).collect();
        let threshold = 1.max(key.chars().count() / 3);
        if let Some(k) = crate::error::nearest(key, &allowed, threshold).first() {
            return format!("{text}\n(did you mean `{k}`?)");
        }
    }
    text
}
