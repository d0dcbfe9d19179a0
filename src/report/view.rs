//! The animated viewer: one self-contained HTML page (inline SVG, a little hand-written
//! JavaScript, the sweep as embedded JSON; nothing fetched from anywhere) that draws the
//! mechanism at every input of a sweep, with a slider, play and pause, zoom and pan, the
//! points' paths, the fixed and moving centrodes, synthesis targets with lines to the achieved
//! points, and a readout of the current input.
//!
//! A centre of body i relative to body j is embedded twice: in j's frame (the fixed centrode,
//! carried by j) and in i's (the moving centrode, carried by i), both as the bodies stood at the
//! initial pose. The page carries a frame-F point p_F to the ground at input k as
//! x_k(f0) + (e_k / e_0) (p_F - x0(f0)), complex numbers, e the base direction f0 -> f1: the
//! moving centrode then rolls on the fixed one as the slider moves.

use serde::Serialize;

use crate::analysis::{in_frame, AnalysisRequest};
use crate::kinematics::icr::Icr;
use crate::kinematics::mechanism::Mechanism;
use crate::report::drawn::{Drawn, DrawnRow};

/// A point of the viewer.
#[derive(Debug, Clone, Serialize)]
pub struct ViewPoint {
    /// Its name.
    pub name: String,
    /// Whether it is a fixed pivot.
    pub fixed: bool,
}

/// A body of the viewer.
#[derive(Debug, Clone, Serialize)]
pub struct ViewBody {
    /// Its name.
    pub name: String,
    /// Its points (indices).
    pub points: Vec<usize>,
    /// Whether it is the ground (drawn as pivot symbols, not as bars).
    pub ground: bool,
    /// Its base pair, which carries points given in its frame.
    pub base: [usize; 2],
}

/// A sliding pair of the viewer: the point and the two guide points its line passes through.
#[derive(Debug, Clone, Serialize)]
pub struct ViewSlide {
    /// The sliding point.
    pub point: usize,
    /// The guide's two points.
    pub on: [usize; 2],
}

/// A requested centre, per frame of the viewer: in the frame of `relative_to` (the fixed
/// centrode) and of `body` (the moving centrode), None where undefined or at infinity.
#[derive(Debug, Clone, Serialize)]
pub struct ViewCentre {
    /// `coupler relative to ground`.
    pub name: String,
    /// The moving body.
    pub body: usize,
    /// The body it moves relative to.
    pub relative_to: usize,
    /// The centre in `relative_to`'s initial frame.
    pub fixed: Vec<Option<[f64; 2]>>,
    /// The centre in `body`'s initial frame.
    pub moving: Vec<Option<[f64; 2]>>,
    /// Where the centre is at infinity, its direction in the ground.
    pub at_infinity: Vec<Option<[f64; 2]>>,
}

/// A synthesis target: its points, the achieved points and the inputs where they were matched.
#[derive(Debug, Clone, Serialize)]
pub struct ViewTarget {
    /// What it follows.
    pub name: String,
    /// The body whose initial frame the points are given in (None: the ground).
    pub frame: Option<usize>,
    /// Target points.
    pub points: Vec<[f64; 2]>,
    /// Achieved points (None where not assembled or at infinity).
    pub achieved: Vec<Option<[f64; 2]>>,
    /// The input of each point, degrees.
    pub input_deg: Vec<f64>,
}

/// The file's own input at a frame: `a * phi_deg + b`.
#[derive(Debug, Clone, Serialize)]
pub struct FileInput {
    /// Its name (the target's input column, `flexion` of `flexion_deg`: a suffix naming
    /// the unit is dropped).
    pub name: String,
    /// Its unit (the target's `input_units`: `deg` or `rad`).
    pub unit: String,
    /// Slope per degree of phi.
    pub a: f64,
    /// Its value at phi = 0.
    pub b: f64,
}

/// Everything the page draws.
#[derive(Debug, Clone, Serialize)]
pub struct View {
    /// Title.
    pub title: String,
    /// Unit of length (may be empty).
    pub units: String,
    /// Points, file order.
    pub points: Vec<ViewPoint>,
    /// Bodies, file order.
    pub bodies: Vec<ViewBody>,
    /// Sliding pairs (drawn as slots along their guides).
    pub slides: Vec<ViewSlide>,
    /// Initial coordinates.
    pub x0: Vec<f64>,
    /// Distinct inputs of the sweep, and how many of them assemble (the frames are all of
    /// them up to [`crate::report::drawn::MAX_DRAWN_INPUTS`], a thinned selection beyond).
    pub inputs: usize,
    /// Of those, assembled on the branch of the initial pose.
    pub inputs_assembled: usize,
    /// Inputs of the frames as shown (degrees of an angle, or a length), increasing.
    pub phi_deg: Vec<f64>,
    /// Their unit (`deg`, or the file's length unit: empty where it gives none).
    pub input_unit: String,
    /// The input as the problem's targets write it (a knee's flexion), shown beside phi
    /// (none where they write phi itself: [`crate::problem::Problem::input_map`]).
    pub file_input: Option<FileInput>,
    /// A linear actuator's two points, drawn as a cylinder and its rod (none without one).
    pub actuator: Option<[usize; 2]>,
    /// Coordinates of every point per frame (the closest configuration where not assembled).
    pub x: Vec<Vec<f64>>,
    /// Whether each frame is on the branch of the initial pose.
    pub assembled: Vec<bool>,
    /// Whether a frame off the branch assembles in another assembly mode (its closest
    /// configuration's residual below [`crate::analysis::OTHER_MODE_RESIDUAL`] L^4).
    pub other_mode: Vec<bool>,
    /// 1/2 |Phi|^2 per frame.
    pub residual: Vec<f64>,
    /// Requested centres.
    pub centres: Vec<ViewCentre>,
    /// Synthesis targets (none for an analysis).
    pub targets: Vec<ViewTarget>,
}

impl View {
    /// The view of an analysis from its drawn inputs (every centre is shown as both
    /// centrodes, from its position in the ground's frame).
    pub fn of_analysis(
        mech: &Mechanism,
        units: &str,
        request: &AnalysisRequest,
        drawn: &Drawn,
    ) -> View {
        let rows = &drawn.rows;
        let x0 = mech.initial_coordinates();
        let pair = |v: crate::numeric::planar::Vec2| [v.x, v.y];
        let centres = request
            .centres
            .iter()
            .enumerate()
            .map(|(r, &(i, j))| {
                let in_body = |b: usize, row: &DrawnRow| {
                    let c = row.ground_centres[r];
                    if b == mech.ground {
                        c.finite().map(pair)
                    } else {
                        in_frame(mech, b, &x0, &row.x, c).finite().map(pair)
                    }
                };
                ViewCentre {
                    name: format!(
                        "{} relative to {}",
                        mech.bodies[i].name, mech.bodies[j].name
                    ),
                    body: i,
                    relative_to: j,
                    fixed: rows.iter().map(|row| in_body(j, row)).collect(),
                    moving: rows.iter().map(|row| in_body(i, row)).collect(),
                    at_infinity: rows
                        .iter()
                        .map(|row| match row.ground_centres[r] {
                            Icr::AtInfinity { direction } => Some(pair(direction)),
                            _ => None,
                        })
                        .collect(),
                }
            })
            .collect();
        View {
            title: request.title.clone(),
            units: units.to_string(),
            points: mech
                .points
                .iter()
                .map(|p| ViewPoint {
                    name: p.name.clone(),
                    fixed: p.fixed,
                })
                .collect(),
            bodies: mech
                .bodies
                .iter()
                .enumerate()
                .map(|(b, body)| {
                    let (b0, b1) = mech.base_pair(b);
                    ViewBody {
                        name: body.name.clone(),
                        points: body.points.clone(),
                        ground: b == mech.ground,
                        base: [b0, b1],
                    }
                })
                .collect(),
            slides: mech
                .slides
                .iter()
                .map(|s| ViewSlide {
                    point: s.point,
                    on: [s.on.0, s.on.1],
                })
                .collect(),
            x0,
            inputs: drawn.distinct_inputs,
            inputs_assembled: drawn.distinct_assembled,
            phi_deg: rows
                .iter()
                .map(|row| crate::analysis::shown_input(mech.input_kind(), row.phi))
                .collect(),
            input_unit: crate::analysis::input_unit(mech.input_kind(), units).to_string(),
            file_input: None,
            actuator: match mech.driver {
                crate::kinematics::Driver::Distance { from, to } => Some([from, to]),
                _ => None,
            },
            x: rows.iter().map(|row| row.x.clone()).collect(),
            assembled: rows.iter().map(|row| row.assembled).collect(),
            other_mode: rows
                .iter()
                .map(|row| crate::analysis::in_other_mode(mech, row.assembled, row.residual))
                .collect(),
            residual: rows.iter().map(|row| row.residual).collect(),
            centres,
            targets: Vec::new(),
        }
    }

    /// Shows the input as the problem file's targets write it beside phi (`map`, from
    /// [`crate::problem::Problem::input_map`]; `theta0` the design's initial driver angle,
    /// radians, used for absolute inputs). Ignored for a length driver.
    pub fn with_input_map(mut self, map: &crate::problem::InputMap, theta0: f64) -> View {
        if self.input_unit == "deg" {
            let (a, b) = map.affine(theta0);
            let unit = if map.radians { "rad" } else { "deg" };
            let name = map
                .name
                .strip_suffix(&format!("_{unit}"))
                .filter(|n| !n.is_empty())
                .unwrap_or(&map.name);
            self.file_input = Some(FileInput {
                name: name.to_string(),
                unit: unit.to_string(),
                a,
                b,
            });
        }
        self
    }

    /// Adds the targets of a problem's `[synthesis]` to the view of its analysis (their
    /// points only: no design is evaluated), those in the ground's frame or a body's.
    pub fn with_problem_targets(mut self, sp: &crate::synthesis::SynthesisProblem) -> View {
        for t in sp
            .targets
            .iter()
            .filter(|t| !t.assembly_only && t.follows.has_position())
        {
            self.targets.push(ViewTarget {
                name: t.name.clone(),
                frame: t.follows.frame(),
                points: t.points.iter().map(|p| [p.x, p.y]).collect(),
                achieved: vec![None; t.points.len()],
                input_deg: Vec::new(),
            });
        }
        self
    }

    /// Adds the targets of a synthesis report (centre targets in a moving frame keep it).
    pub fn with_targets(
        mut self,
        sp: &crate::synthesis::SynthesisProblem,
        report: &crate::synthesis::SynthReport,
    ) -> View {
        let targets = sp.targets.iter().filter(|t| !t.assembly_only);
        for (t, tr) in targets.zip(&report.targets) {
            if !t.follows.has_position() {
                continue;
            }
            self.targets.push(ViewTarget {
                name: t.name.clone(),
                frame: t.follows.frame(),
                points: tr.points.iter().filter_map(|p| p.target).collect(),
                achieved: tr.points.iter().map(|p| p.achieved).collect(),
                input_deg: tr.points.iter().map(|p| p.input_deg).collect(),
            });
        }
        self
    }

    /// The page: the viewer's script and style with this view embedded as JSON.
    pub fn html(&self) -> String {
        let json = serde_json::to_string(self).expect("a view serialises");
        // JSON inside <script>: "</" must not close the element.
        let json = json.replace("</", "<\\/");
        let title = html_escape(if self.title.is_empty() {
            "centrode"
        } else {
            &self.title
        });
        format!(
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>{title}</title>\n<style>\n{}</style>\n</head>\n<body>\n{}\n<script id=\"view-data\" type=\"application/json\">{json}</script>\n<script>\n{}</script>\n</body>\n</html>\n",
            include_str!("viewer/viewer.css"),
            include_str!("viewer/body.html"),
            include_str!("viewer/viewer.js"),
        )
    }
}

/// Escapes text for HTML.
fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}
