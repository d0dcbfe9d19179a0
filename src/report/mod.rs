//! Result files (feature `report`): atomic writes, the analysis CSV, the comparison tables,
//! the plots ([`plot`]) and the animated HTML viewer ([`view`]).
//!
//! Every file is written to a temporary file beside its destination and renamed into place, so
//! an interrupted run never leaves a truncated file that looks complete.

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
    let mut w = csv::Writer::from_writer(Vec::new());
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
    w.write_record(&header).expect("writing to memory");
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
    for k in 0..s.len() {
        let mut row = vec![num(crate::analysis::input_degrees(s.phi[k]))];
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
