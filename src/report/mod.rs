//! Result files (feature `report`): atomic writes, the analysis CSV, the comparison tables,
//! the plots ([`plot`]) and the animated HTML viewer ([`view`]).
//!
//! Every file is written to a temporary file beside its destination and renamed into place, so
//! an interrupted run never leaves a truncated file that looks complete; a command's files are
//! written as a set ([`write_set`]) whose `manifest.json`, written last, says which files belong
//! to it.

pub mod compare;
pub mod plot;
pub mod png;
pub mod view;

use std::io::Write;
use std::path::Path;

use serde::Serialize;

use crate::analysis::{Analysis, AnalysisRequest};
use crate::kinematics::icr::Icr;
use crate::kinematics::mechanism::Mechanism;

/// Writes `bytes` to `path` atomically (temporary file, then rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })
}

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

/// Writes a command's result files into `dir` as one set: every file to a temporary file
/// first (`.<name>.tmp<pid>`; temporary files of an earlier run killed in its write are
/// removed), then, once all are written, the old manifest removed, every file renamed into
/// place and [`MANIFEST`] written last, naming the command and each file with its size. A set
/// whose manifest is missing, or does not list a file, is not complete. On any failure no
/// temporary file is left behind and the error is returned.
pub fn write_set(dir: &Path, command: &str, files: &[(String, Content)]) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    remove_stale_temporaries(dir, files.iter().map(|(n, _)| n.as_str()).chain([MANIFEST]));
    let pid = std::process::id();
    let temp = |name: &str| dir.join(format!(".{name}.tmp{pid}"));
    let cleanup = |upto: usize| {
        for (name, _) in &files[..upto] {
            let _ = std::fs::remove_file(temp(name));
        }
    };
    let mut sizes = Vec::with_capacity(files.len());
    for (k, (name, content)) in files.iter().enumerate() {
        let written = std::fs::File::create(temp(name)).and_then(|f| {
            let mut w = std::io::BufWriter::with_capacity(1 << 20, f);
            match content {
                Content::Bytes(bytes) => w.write_all(bytes)?,
                Content::Stream(write) => write(&mut w)?,
            }
            let f = w.into_inner().map_err(|e| e.into_error())?;
            f.sync_all()?;
            f.metadata().map(|m| m.len())
        });
        match written {
            Ok(size) => sizes.push(size),
            Err(e) => {
                cleanup(k + 1);
                return Err(e);
            }
        }
    }
    match std::fs::remove_file(dir.join(MANIFEST)) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            cleanup(files.len());
            return Err(e);
        }
        _ => {}
    }
    for (k, (name, _)) in files.iter().enumerate() {
        if let Err(e) = std::fs::rename(temp(name), dir.join(name)) {
            for (rest, _) in &files[k..] {
                let _ = std::fs::remove_file(temp(rest));
            }
            return Err(e);
        }
    }
    let manifest = serde_json::json!({
        "command": command,
        "files": files
            .iter()
            .zip(&sizes)
            .map(|((name, _), size)| serde_json::json!({ "name": name, "bytes": size }))
            .collect::<Vec<_>>(),
    });
    let text = serde_json::to_string_pretty(&manifest).map_err(std::io::Error::other)?;
    write_atomic(&dir.join(MANIFEST), text.as_bytes())
}

/// Removes `.<name>.tmp<digits>` files of `names` in `dir` (left by a run killed while it wrote).
fn remove_stale_temporaries<'a>(dir: &Path, names: impl Iterator<Item = &'a str>) {
    let names: Vec<String> = names.map(|n| format!(".{n}.tmp")).collect();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let file = entry.file_name();
        let Some(file) = file.to_str() else { continue };
        let stale = names.iter().any(|prefix| {
            file.strip_prefix(prefix.as_str())
                .is_some_and(|pid| !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit()))
        });
        if stale {
            let _ = std::fs::remove_file(entry.path());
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

/// The analysis table as CSV: `phi_deg`, the moving points' coordinates (file order), the
/// optional columns of `columns`, the accelerations when the analysis has them (`<P>_ax`,
/// `<P>_ay` and, with angles, `alpha_<body>`), the requested centres (`icr_<body>_<relative_to>`
/// or, in another body's frame, `icr_<body>_<relative_to>_in_<frame>`), `residual` and
/// `assembled`. Derivatives are per unit input (length/rad, length/rad^2, rad/rad, 1/rad), or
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

/// [`analysis_csv`] streamed into `out`, row by row.
pub fn write_analysis_csv(
    out: &mut dyn Write,
    mech: &Mechanism,
    request: &AnalysisRequest,
    analysis: &Analysis,
    columns: CsvColumns,
) -> std::io::Result<()> {
    let mut w = csv::Writer::from_writer(out);
    let accelerations = !analysis.xddot.is_empty();
    let velocities = columns.velocities || accelerations;
    let bodies = if columns.angles {
        analysis.body_motion(mech)
    } else {
        Vec::new()
    };
    let transmissions = if columns.angles {
        analysis.transmission(mech)
    } else {
        Vec::new()
    };
    let mut header = vec!["phi_deg".to_string()];
    let per_point = |header: &mut Vec<String>, suffix: [&str; 2]| {
        for &p in &mech.moving {
            let n = &mech.points[p].name;
            header.push(format!("{n}_{}", suffix[0]));
            header.push(format!("{n}_{}", suffix[1]));
        }
    };
    per_point(&mut header, ["x", "y"]);
    if velocities {
        per_point(&mut header, ["vx", "vy"]);
    }
    if accelerations {
        per_point(&mut header, ["ax", "ay"]);
    }
    for m in &bodies {
        header.push(format!("angle_{}", mech.bodies[m.body].name));
    }
    if velocities {
        for m in &bodies {
            header.push(format!("omega_{}", mech.bodies[m.body].name));
        }
    }
    if accelerations {
        for m in &bodies {
            header.push(format!("alpha_{}", mech.bodies[m.body].name));
        }
    }
    for t in &transmissions {
        header.push(format!("transmission_{}", mech.points[t.joint.0].name));
    }
    for (r, &(i, j)) in analysis.pairs.iter().enumerate() {
        let (a, b) = (&mech.bodies[i].name, &mech.bodies[j].name);
        let name = match analysis.frames.get(r).copied().flatten() {
            Some(f) => format!("icr_{a}_{b}_in_{}", mech.bodies[f].name),
            None => format!("icr_{a}_{b}"),
        };
        header.push(format!("{name}_x"));
        header.push(format!("{name}_y"));
    }
    header.push("residual".into());
    header.push("assembled".into());
    w.write_record(&header)?;
    let s = &analysis.sweep;
    let num = |v: f64| {
        if v.is_finite() {
            format!("{v:?}")
        } else {
            String::new()
        }
    };
    let opt = |v: Option<f64>| v.map_or(String::new(), num);
    // Time derivatives at the input speed: v = x' w, a = x'' w^2 + x' w'.
    let (w1, w2, dw) = match request.input_speed {
        Some(sp) => (sp.speed, sp.speed * sp.speed, sp.acceleration),
        None => (1.0, 1.0, 0.0),
    };
    let mut row = Vec::with_capacity(header.len());
    for k in 0..s.len() {
        row.clear();
        row.push(num(crate::analysis::input_degrees(s.phi[k])));
        let x = s.pose(k);
        for &p in &mech.moving {
            row.push(num(x[2 * p]));
            row.push(num(x[2 * p + 1]));
        }
        let v = s.velocity(k);
        if velocities {
            for &p in &mech.moving {
                for c in 0..2 {
                    row.push(if s.has_velocity[k] {
                        num(v[2 * p + c] * w1)
                    } else {
                        String::new()
                    });
                }
            }
        }
        if accelerations {
            let a = analysis.acceleration(k);
            for &p in &mech.moving {
                for c in 0..2 {
                    row.push(opt(a.map(|a| a[2 * p + c] * w2 + v[2 * p + c] * dw)));
                }
            }
        }
        for m in &bodies {
            row.push(num(m.angle[k].to_degrees()));
        }
        if velocities {
            for m in &bodies {
                row.push(opt(m.omega[k].map(|o| o * w1)));
            }
        }
        if accelerations {
            for m in &bodies {
                row.push(opt(m.alpha[k]
                    .zip(m.omega[k])
                    .map(|(al, o)| al * w2 + o * dw)));
            }
        }
        for t in &transmissions {
            row.push(opt(t.angle[k].map(f64::to_degrees)));
        }
        for c in &analysis.centres[k] {
            match c {
                Icr::Finite(p) => {
                    row.push(num(p.x));
                    row.push(num(p.y));
                }
                _ => {
                    row.push(String::new());
                    row.push(String::new());
                }
            }
        }
        row.push(num(s.residual[k]));
        row.push(s.assembled[k].to_string());
        w.write_record(&row)?;
    }
    w.flush()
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
    use super::{write_set, Content, MANIFEST};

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
            .filter(|n| n.contains(".tmp"))
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_set_is_written_whole_with_its_manifest_last() {
        let dir = tempfile::tempdir().unwrap();
        // A temporary file of an earlier run killed while it wrote.
        std::fs::write(dir.path().join(".a.csv.tmp12345"), b"half").unwrap();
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
}
