//! Result files (feature `report`): atomic writes, the analysis CSV, the comparison tables,
//! and the plots ([`plot`]).
//!
//! Every file is written to a temporary file beside its destination and renamed into place, so
//! an interrupted run never leaves a truncated file that looks complete.

pub mod compare;
pub mod plot;

use std::io::Write;
use std::path::Path;

use serde::Serialize;

use crate::analysis::Analysis;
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

/// The analysis table as CSV: `phi_deg`, the moving points' coordinates (file order), their
/// velocities per unit input when `velocities` is set, the requested centres, `residual` and
/// `assembled`. A centre at infinity or undefined leaves its two fields empty.
pub fn analysis_csv(mech: &Mechanism, analysis: &Analysis, velocities: bool) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["phi_deg".to_string()];
    for &p in &mech.moving {
        let n = &mech.points[p].name;
        header.push(format!("{n}_x"));
        header.push(format!("{n}_y"));
    }
    if velocities {
        for &p in &mech.moving {
            let n = &mech.points[p].name;
            header.push(format!("{n}_vx"));
            header.push(format!("{n}_vy"));
        }
    }
    for &(i, j) in &analysis.pairs {
        let (a, b) = (&mech.bodies[i].name, &mech.bodies[j].name);
        header.push(format!("icr_{a}_{b}_x"));
        header.push(format!("icr_{a}_{b}_y"));
    }
    header.push("residual".into());
    header.push("assembled".into());
    w.write_record(&header).expect("writing to memory");
    let s = &analysis.sweep;
    let num = |v: f64| {
        if v.is_finite() {
            format!("{v:?}")
        } else {
            String::new()
        }
    };
    for k in 0..s.len() {
        let mut row = vec![num(crate::analysis::input_degrees(s.phi[k]))];
        let x = s.pose(k);
        for &p in &mech.moving {
            row.push(num(x[2 * p]));
            row.push(num(x[2 * p + 1]));
        }
        if velocities {
            let v = s.velocity(k);
            for &p in &mech.moving {
                if s.has_velocity[k] {
                    row.push(num(v[2 * p]));
                    row.push(num(v[2 * p + 1]));
                } else {
                    row.push(String::new());
                    row.push(String::new());
                }
            }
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
        w.write_record(&row).expect("writing to memory");
    }
    w.into_inner().expect("writing to memory")
}

/// Rows as CSV with a header from their field names.
pub fn csv_of<T: Serialize>(rows: &[T]) -> Result<Vec<u8>, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r)?;
    }
    w.into_inner().map_err(|e| e.into_error().into())
}
