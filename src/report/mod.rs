//! Result files (feature `report`): atomic writes, the analysis CSV, the comparison tables,
//! the plots ([`plot`]) and the animated HTML viewer ([`view`]).
//!
//! Every file is written to a temporary file beside its destination and renamed into place, so
//! an interrupted run never leaves a truncated file that looks complete; a command's files are
//! written as a set ([`write_set`]) whose `manifest.json`, written last, says which files belong
//! to it.

pub mod cad;
pub mod comparison;
pub mod curves_plot;
pub mod drawn;
mod exact;
pub mod input_plot;
pub mod plot;
pub mod png;
pub mod profiles;
pub mod spool;
pub mod view;

use std::io::Write;
use std::ops::ControlFlow;
use std::path::Path;

use serde::Serialize;

use crate::analysis::{
    analyze_streamed_with, body_acceleration, body_rate, AnalysedRow, Analysis, AnalysisRequest,
    Summary, SummaryBuilder,
};
use crate::kinematics::mechanism::Mechanism;
use drawn::{Drawn, DrawnBuilder};

/// A figure that could not be drawn or rendered.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FigureError {
    /// The plotting backend failed.
    #[error("plotting: {0}")]
    Plot(String),
    /// The SVG could not be rendered as a PNG.
    #[error("rendering the PNG: {0}")]
    Render(String),
}

pub use crate::files::write_atomic;

/// Name of the list of a result set's files, written last by [`write_set`].
pub const MANIFEST: &str = "manifest.json";

/// A function that streams a file's content into a writer.
pub type StreamFn<'a> = Box<dyn Fn(&mut dyn Write) -> std::io::Result<()> + 'a>;

/// The content of one file of a result set: its bytes, or a function that streams them into
/// the file (a large table written row by row, never held in memory whole).
pub enum Content<'a> {
    /// The bytes.
    Bytes(Vec<u8>),
    /// Writes the content (through a buffer) into the file.
    Stream(StreamFn<'a>),
}

impl From<Vec<u8>> for Content<'_> {
    fn from(bytes: Vec<u8>) -> Self {
        Content::Bytes(bytes)
    }
}

impl From<String> for Content<'_> {
    fn from(text: String) -> Self {
        Content::Bytes(text.into_bytes())
    }
}

/// A command's result files, written into a folder as one set. Each set stages its files in a
/// folder of its own inside the destination (`.staging-<pid>-<n>`), so sets written at once by
/// several processes never touch each other's files; [`ResultSet::commit`] then, holding an
/// advisory lock on the destination's `.lock` (so that commits into one folder take turns),
/// removes the old manifest, renames every file into place and writes [`MANIFEST`] last,
/// naming the command and each file with its size. A set whose manifest is missing, or does
/// not list a file, is not complete. A set dropped before its commit, or whose commit fails,
/// removes its staging folder; staging folders and temporary files of processes no longer
/// running (killed while they wrote) are removed when a set is created.
pub struct ResultSet {
    dir: std::path::PathBuf,
    staging: std::path::PathBuf,
    command: String,
    /// The files written so far, with their sizes.
    files: Vec<(String, u64)>,
}

/// Prefix of a set's staging folder.
const STAGING: &str = ".staging-";

impl ResultSet {
    /// A set of `command`'s files in `dir` (created if missing).
    pub fn create(dir: &Path, command: &str) -> std::io::Result<ResultSet> {
        use std::sync::atomic::{AtomicU64, Ordering};
        static SETS: AtomicU64 = AtomicU64::new(0);
        std::fs::create_dir_all(dir)?;
        remove_stale_staging(dir);
        let n = SETS.fetch_add(1, Ordering::Relaxed);
        let staging = dir.join(format!("{STAGING}{}-{n}", std::process::id()));
        std::fs::create_dir(&staging)?;
        Ok(ResultSet {
            dir: dir.to_path_buf(),
            staging,
            command: command.to_string(),
            files: Vec::new(),
        })
    }

    /// The folder where the set's files wait for the commit (also the place for a command's
    /// scratch files, removed with it).
    pub fn staging(&self) -> &Path {
        &self.staging
    }

    fn temp(&self, name: &str) -> std::path::PathBuf {
        self.staging.join(name)
    }

    /// Writes file `name` of the set (to its staging folder) from what `write` streams into
    /// it (through a buffer), and returns what `write` returns.
    pub fn stream<T>(
        &mut self,
        name: &str,
        write: impl FnOnce(&mut dyn Write) -> std::io::Result<T>,
    ) -> std::io::Result<T> {
        let temp = self.temp(name);
        // A name may hold folders (`problem/budget_300/compare.md`).
        if let Some(parent) = temp.parent() {
            std::fs::create_dir_all(parent)?;
        }
        let written = std::fs::File::create(&temp).and_then(|f| {
            let mut w = std::io::BufWriter::with_capacity(1 << 20, f);
            let value = write(&mut w)?;
            let f = w.into_inner().map_err(|e| e.into_error())?;
            f.sync_all()?;
            Ok((value, f.metadata()?.len()))
        });
        match written {
            Ok((value, size)) => {
                self.files.retain(|(n, _)| n != name);
                self.files.push((name.to_string(), size));
                Ok(value)
            }
            Err(e) => {
                let _ = std::fs::remove_file(&temp);
                Err(e)
            }
        }
    }

    /// Writes file `name` of the set with `content`.
    pub fn add(&mut self, name: &str, content: &Content) -> std::io::Result<()> {
        self.stream(name, |w| match content {
            Content::Bytes(bytes) => w.write_all(bytes),
            Content::Stream(write) => write(w),
        })
    }

    /// Moves the files into place and writes the manifest, holding the destination's lock.
    pub fn commit(self) -> std::io::Result<()> {
        let lock = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(self.dir.join(".lock"))?;
        lock.lock()?;
        match std::fs::remove_file(self.dir.join(MANIFEST)) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(e),
            _ => {}
        }
        for (name, _) in &self.files {
            let to = self.dir.join(name);
            if let Some(parent) = to.parent() {
                std::fs::create_dir_all(parent)?;
            }
            std::fs::rename(self.temp(name), to)?;
        }
        let manifest = serde_json::json!({
            "command": self.command,
            "files": self
                .files
                .iter()
                .map(|(name, size)| serde_json::json!({ "name": name, "bytes": size }))
                .collect::<Vec<_>>(),
        });
        let text = serde_json::to_string_pretty(&manifest).map_err(std::io::Error::other)?;
        write_atomic(&self.staging.join(MANIFEST), text.as_bytes())?;
        std::fs::rename(self.staging.join(MANIFEST), self.dir.join(MANIFEST))
        // The lock is released when `lock` closes, the staging folder removed on drop.
    }
}

impl Drop for ResultSet {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.staging);
    }
}

/// Writes a command's result files into `dir` as one [`ResultSet`]. On any failure no
/// temporary file is left behind and the error is returned.
pub fn write_set(dir: &Path, command: &str, files: &[(String, Content)]) -> std::io::Result<()> {
    let mut set = ResultSet::create(dir, command)?;
    for (name, content) in files {
        set.add(name, content)?;
    }
    set.commit()
}

/// Whether process `pid` may still be running: on Linux, whether `/proc/<pid>` exists;
/// elsewhere it is assumed to be (its files are kept).
fn may_be_running(pid: u32) -> bool {
    let proc = Path::new("/proc");
    !proc.join("self").exists() || proc.join(pid.to_string()).exists()
}

/// Removes, in `dir`, the staging folders (`.staging-<pid>-<n>`) and the temporary files of
/// [`write_atomic`] (`.<name>.tmp<pid>`) of processes no longer running.
fn remove_stale_staging(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let file = entry.file_name();
        let Some(file) = file.to_str() else { continue };
        let pid = if let Some(rest) = file.strip_prefix(STAGING) {
            rest.split('-').next()
        } else if file.starts_with('.') {
            file.rsplit_once(".tmp").map(|(_, pid)| pid)
        } else {
            None
        };
        let Some(pid) = pid.and_then(|p| p.parse::<u32>().ok()) else {
            continue;
        };
        if pid != std::process::id() && !may_be_running(pid) {
            let path = entry.path();
            let _ = if path.is_dir() {
                std::fs::remove_dir_all(path)
            } else {
                std::fs::remove_file(path)
            };
        }
    }
}

/// Optional columns of the analysis CSV.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CsvColumns {
    /// Each moving point's velocity (`<P>_vx`, `<P>_vy`) and, with `angles`, each body's
    /// angular velocity (`omega_<body>`).
    pub velocities: bool,
    /// Each moving body's rotation from its initial pose (`angle_<body>`, degrees) and the
    /// transmission angle of every joint of two moving binary links (`transmission_<joint>`,
    /// degrees).
    pub angles: bool,
}

/// The rows of the analysis table (see [`analysis_csv`]): its header and, per analysed input,
/// one line, formatted into a reused buffer.
pub struct AnalysisCsv<'m> {
    mech: &'m Mechanism,
    velocities: bool,
    accelerations: bool,
    /// The moving bodies ([`Mechanism::moving_bodies`]) with angle columns (none without
    /// `angles`), and the joints with transmission angles.
    bodies: Vec<usize>,
    transmissions: Vec<crate::kinematics::motion::TransmissionAt>,
    /// Time derivatives at the input speed: v = x' w, a = x'' w^2 + x' w'.
    w1: f64,
    w2: f64,
    dw: f64,
}

impl<'m> AnalysisCsv<'m> {
    /// The table of `request`'s analysis of `mech` with `columns`.
    pub fn new(mech: &'m Mechanism, request: &AnalysisRequest, columns: CsvColumns) -> Self {
        let (w1, w2, dw) = match request.input_speed {
            Some(sp) => (sp.speed, sp.speed * sp.speed, sp.acceleration),
            None => (1.0, 1.0, 0.0),
        };
        AnalysisCsv {
            mech,
            velocities: columns.velocities || request.accelerations,
            accelerations: request.accelerations,
            bodies: if columns.angles {
                mech.moving_bodies()
            } else {
                Vec::new()
            },
            transmissions: if columns.angles {
                mech.transmissions()
            } else {
                Vec::new()
            },
            w1,
            w2,
            dw,
        }
    }

    /// The column names.
    pub fn header(&self, request: &AnalysisRequest) -> Vec<String> {
        let mech = self.mech;
        // The input: degrees of an angle, or a length in the file's unit.
        let input = match mech.input_kind() {
            crate::kinematics::InputKind::Angle => "phi_deg",
            crate::kinematics::InputKind::Length => "input",
        };
        let mut header = vec![input.to_string()];
        let per_point = |header: &mut Vec<String>, suffix: [&str; 2]| {
            for &p in &mech.moving {
                let n = &mech.points[p].name;
                header.push(format!("{n}_{}", suffix[0]));
                header.push(format!("{n}_{}", suffix[1]));
            }
        };
        per_point(&mut header, ["x", "y"]);
        if self.velocities {
            per_point(&mut header, ["vx", "vy"]);
        }
        if self.accelerations {
            per_point(&mut header, ["ax", "ay"]);
        }
        let per_body = |header: &mut Vec<String>, prefix: &str| {
            for &b in &self.bodies {
                header.push(format!("{prefix}_{}", mech.bodies[b].name));
            }
        };
        per_body(&mut header, "angle");
        if self.velocities {
            per_body(&mut header, "omega");
        }
        if self.accelerations {
            per_body(&mut header, "alpha");
        }
        for j in self.transmissions.iter().map(|t| t.point()) {
            header.push(format!("transmission_{}", mech.points[j].name));
        }
        for (r, &(i, j)) in request.centres.iter().enumerate() {
            let (a, b) = (&mech.bodies[i].name, &mech.bodies[j].name);
            let name = match request.frame(r) {
                Some(f) => format!("icr_{a}_{b}_in_{}", mech.bodies[f].name),
                None => format!("icr_{a}_{b}"),
            };
            header.push(format!("{name}_x"));
            header.push(format!("{name}_y"));
        }
        header.push("residual".into());
        header.push("assembled".into());
        header.push("other_mode".into());
        header
    }

    /// Writes the header line (names quoted where CSV needs it).
    pub fn write_header(
        &self,
        out: &mut dyn Write,
        request: &AnalysisRequest,
    ) -> std::io::Result<()> {
        let mut w = csv::Writer::from_writer(out);
        w.write_record(self.header(request))?;
        w.flush()
    }

    /// Appends the line of `row` to `line`: numbers in full precision (the shortest text that
    /// reads back as the same f64), a field left empty where the value is not available (a
    /// centre at infinity or undefined, a derivative where not assembled or singular), no field
    /// that needs quoting.
    pub fn line(&self, line: &mut Vec<u8>, row: &AnalysedRow) {
        let mech = self.mech;
        let mut first = true;
        let mut field = |line: &mut Vec<u8>, v: Option<f64>| {
            if !first {
                line.push(b',');
            }
            first = false;
            if let Some(v) = v.filter(|v| v.is_finite()) {
                let _ = write!(line, "{v:?}");
            }
        };
        field(
            line,
            Some(crate::analysis::shown_input(mech.input_kind(), row.phi)),
        );
        let x = row.x;
        for &p in &mech.moving {
            field(line, Some(x[2 * p]));
            field(line, Some(x[2 * p + 1]));
        }
        let (w1, w2, dw) = (self.w1, self.w2, self.dw);
        if self.velocities {
            for &p in &mech.moving {
                for c in 0..2 {
                    field(line, row.xdot.map(|v| v[2 * p + c] * w1));
                }
            }
        }
        if self.accelerations {
            for &p in &mech.moving {
                for c in 0..2 {
                    let a = row.xdot.zip(row.xddot);
                    field(line, a.map(|(v, a)| a[2 * p + c] * w2 + v[2 * p + c] * dw));
                }
            }
        }
        // The angles of the moving bodies, all of which are in `row.angles` in this order
        // (the analysis computes them for these columns).
        for m in 0..self.bodies.len() {
            field(line, row.angles.get(m).map(|a| a.to_degrees()));
        }
        let omega = |b: usize| row.xdot.map(|v| body_rate(mech, b, x, v));
        if self.velocities {
            for &b in &self.bodies {
                field(line, omega(b).map(|o| o * w1));
            }
        }
        if self.accelerations {
            for &b in &self.bodies {
                let alpha = row
                    .xdot
                    .zip(row.xddot)
                    .map(|(v, a)| body_acceleration(mech, b, x, v, a));
                field(line, alpha.zip(omega(b)).map(|(al, o)| al * w2 + o * dw));
            }
        }
        for at in &self.transmissions {
            let t = row.assembled.then(|| at.angle(x));
            field(line, t.map(f64::to_degrees));
        }
        for c in row.centres {
            let p = c.finite();
            field(line, p.map(|p| p.x));
            field(line, p.map(|p| p.y));
        }
        field(line, Some(row.residual));
        line.extend_from_slice(if row.assembled { b",true" } else { b",false" });
        let other = crate::analysis::in_other_mode(mech, row.assembled, row.residual);
        line.extend_from_slice(if other { b",true\n" } else { b",false\n" });
    }
}

/// The analysis table as CSV: `phi_deg`, the moving points' coordinates (file order), the
/// optional columns of `columns`, the accelerations when the analysis has them (`<P>_ax`,
/// `<P>_ay` and, with angles, `alpha_<body>`), the requested centres (`icr_<body>_<relative_to>`
/// or, in another body's frame, `icr_<body>_<relative_to>_in_<frame>`), `residual`,
/// `assembled` (on the branch of the initial pose) and `other_mode` (off it, but assembled in
/// another assembly mode: [`crate::analysis::in_other_mode`]). Derivatives are per unit input (length/rad, length/rad^2, rad/rad, 1/rad), or
/// in time at the request's input speed (length/s, length/s^2, rad/s, rad/s^2). A value that
/// is not available (a centre at infinity or undefined, a derivative where not assembled or
/// singular) leaves its field empty.
pub fn analysis_csv(
    mech: &Mechanism,
    request: &AnalysisRequest,
    analysis: &Analysis,
    columns: CsvColumns,
) -> Vec<u8> {
    let mut bytes = Vec::new();
    write_analysis_csv(&mut bytes, mech, request, analysis, columns).expect("writing to memory");
    bytes
}

/// [`analysis_csv`] of a stored analysis streamed into `out`, row by row.
pub fn write_analysis_csv(
    out: &mut dyn Write,
    mech: &Mechanism,
    request: &AnalysisRequest,
    analysis: &Analysis,
    columns: CsvColumns,
) -> std::io::Result<()> {
    // Angle columns of an analysis made without the rotations: computed here.
    let motion = (columns.angles && analysis.angles.is_empty())
        .then(|| analysis.body_motion(mech))
        .filter(|m| !m.is_empty());
    let mut angles = Vec::new();
    let table = AnalysisCsv::new(mech, request, columns);
    table.write_header(out, request)?;
    let mut line = Vec::new();
    for k in 0..analysis.sweep.len() {
        line.clear();
        let row = analysis.row(k);
        match &motion {
            Some(motion) => {
                angles.clear();
                angles.extend(motion.iter().map(|b| b.angle[k]));
                table.line(
                    &mut line,
                    &AnalysedRow {
                        angles: &angles,
                        ..row
                    },
                );
            }
            None => table.line(&mut line, &row),
        }
        out.write_all(&line)?;
    }
    Ok(())
}

/// What a streamed analysis leaves besides its table: the summary and the drawn inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct Streamed {
    /// The summary of the sweep.
    pub summary: Summary,
    /// The inputs the plot draws and the viewer shows.
    pub drawn: Drawn,
}

/// Analyses `request` ([`analyze_streamed`](crate::analysis::analyze_streamed)) and streams its [`analysis_csv`] into the writer
/// of `table` as the sweep goes, in the order of the inputs, holding no pose beyond the one at
/// hand: lines of the inputs below 0 are spooled in the folder of `table` (see [`spool`]);
/// with `table` None, only the summary and the drawn inputs are collected. The table is that
/// of [`analysis_csv`] of [`crate::analysis::analyze`], byte for byte.
pub fn stream_analysis(
    table: Option<(&mut dyn Write, &Path)>,
    mech: &Mechanism,
    request: &AnalysisRequest,
    columns: CsvColumns,
) -> std::io::Result<Streamed> {
    let never = std::sync::atomic::AtomicBool::new(false);
    stream_analysis_until(table, mech, request, columns, &never)
}

/// [`stream_analysis`], stopped as soon as `interrupt` is set (by Ctrl-C, say): the sweep ends
/// at the input at hand and the error is of kind [`std::io::ErrorKind::Interrupted`].
pub fn stream_analysis_until(
    table: Option<(&mut dyn Write, &Path)>,
    mech: &Mechanism,
    request: &AnalysisRequest,
    columns: CsvColumns,
    interrupt: &std::sync::atomic::AtomicBool,
) -> std::io::Result<Streamed> {
    let mut summary = SummaryBuilder::new(request.phi.len(), request.centres.len())
        .for_mechanism(mech)
        .with_straight_line(request.straight_line);
    let mut drawn = DrawnBuilder::new(&request.phi);
    let format = AnalysisCsv::new(mech, request, columns);
    let mut lines = match table {
        Some((out, spool_dir)) => {
            format.write_header(out, request)?;
            Some(spool::InputOrder::new(
                out,
                &request.phi,
                spool_dir,
                spool::SPOOL_BLOCK,
            ))
        }
        None => None,
    };
    let mut line = Vec::new();
    let mut failed = None;
    let angles = request.angles || columns.angles;
    let _ = analyze_streamed_with(mech, request, angles, |row| {
        if interrupt.load(std::sync::atomic::Ordering::Relaxed) {
            failed = Some(std::io::Error::new(
                std::io::ErrorKind::Interrupted,
                "interrupted",
            ));
            return ControlFlow::Break(());
        }
        summary.add(row);
        drawn.add(row);
        if let Some(lines) = &mut lines {
            line.clear();
            format.line(&mut line, row);
            if let Err(e) = lines.put(row.k, &line) {
                failed = Some(e);
                return ControlFlow::Break(());
            }
        }
        ControlFlow::Continue(())
    });
    if let Some(e) = failed {
        return Err(e);
    }
    if let Some(lines) = lines {
        lines.finish()?;
    }
    Ok(Streamed {
        summary: summary.finish(),
        drawn: drawn.finish(),
    })
}

/// Rows as CSV with a header from their field names.
pub fn csv_of<T: Serialize>(rows: &[T]) -> Result<Vec<u8>, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r)?;
    }
    w.into_inner().map_err(|e| e.into_error().into())
}

#[cfg(test)]
mod tests {
    use super::{write_set, Content, ResultSet, MANIFEST};

    /// Files whose contents name them; every second one streamed.
    fn set(names: &[&str]) -> Vec<(String, Content<'static>)> {
        names
            .iter()
            .enumerate()
            .map(|(k, n)| {
                let text = format!("contents of {n}");
                let content = if k % 2 == 0 {
                    text.into()
                } else {
                    Content::Stream(Box::new(move |w| w.write_all(text.as_bytes())))
                };
                (n.to_string(), content)
            })
            .collect()
    }

    fn leftovers(dir: &std::path::Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .filter(|n| n.contains(".tmp") || n.starts_with(super::STAGING))
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_set_is_written_whole_with_its_manifest_last() {
        let dir = tempfile::tempdir().unwrap();
        // A temporary file of an earlier run killed while it wrote.
        // (pid 4000000000 is beyond any pid_max, so no process of that pid runs).
        std::fs::write(dir.path().join(".a.csv.tmp4000000000"), b"half").unwrap();
        std::fs::create_dir(dir.path().join(".staging-4000000000-0")).unwrap();
        write_set(dir.path(), "test", &set(&["a.csv", "b.svg"])).unwrap();
        for n in ["a.csv", "b.svg"] {
            let text = std::fs::read_to_string(dir.path().join(n)).unwrap();
            assert_eq!(text, format!("contents of {n}"));
        }
        let manifest: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.path().join(MANIFEST)).unwrap())
                .unwrap();
        assert_eq!(manifest["command"], "test");
        assert_eq!(manifest["files"][1]["name"], "b.svg");
        assert_eq!(manifest["files"][1]["bytes"], "contents of b.svg".len());
        assert!(
            leftovers(dir.path()).is_empty(),
            "{:?}",
            leftovers(dir.path())
        );
    }

    #[test]
    fn a_set_that_cannot_be_completed_has_no_manifest_and_leaves_no_temporary_file() {
        let dir = tempfile::tempdir().unwrap();
        write_set(dir.path(), "test", &set(&["a.csv", "b.svg"])).unwrap();
        // The second file of the next set cannot be renamed into place (a folder is there).
        std::fs::create_dir(dir.path().join("c.json")).unwrap();
        std::fs::write(dir.path().join("c.json").join("keep"), b"x").unwrap();
        let e = write_set(dir.path(), "test", &set(&["a.csv", "c.json", "d.txt"]));
        assert!(e.is_err());
        assert!(
            !dir.path().join(MANIFEST).exists(),
            "an incomplete set has no manifest"
        );
        assert!(!dir.path().join("d.txt").exists());
        assert!(
            leftovers(dir.path()).is_empty(),
            "{:?}",
            leftovers(dir.path())
        );
    }

    #[test]
    fn a_set_that_fails_while_streaming_or_is_dropped_leaves_the_old_set_alone() {
        let dir = tempfile::tempdir().unwrap();
        write_set(dir.path(), "test", &set(&["a.csv", "b.svg"])).unwrap();
        let manifest = std::fs::read_to_string(dir.path().join(MANIFEST)).unwrap();
        // A table that fails half-way (a full disk), after one file of the new set.
        let mut s = ResultSet::create(dir.path(), "test").unwrap();
        s.add("b.svg", &"new".to_string().into()).unwrap();
        let e = s.stream("a.csv", |w| {
            w.write_all(b"half a table")?;
            Err::<(), _>(std::io::Error::other("no space left"))
        });
        assert!(e.is_err());
        drop(s);
        assert!(
            leftovers(dir.path()).is_empty(),
            "{:?}",
            leftovers(dir.path())
        );
        for n in ["a.csv", "b.svg"] {
            let text = std::fs::read_to_string(dir.path().join(n)).unwrap();
            assert_eq!(text, format!("contents of {n}"), "the old {n} untouched");
        }
        assert_eq!(
            std::fs::read_to_string(dir.path().join(MANIFEST)).unwrap(),
            manifest
        );
    }
}
