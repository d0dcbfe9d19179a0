//! The inputs a plot draws and the viewer shows: all of them up to [`MAX_DRAWN_INPUTS`];
//! beyond, every k-th in increasing input order (and the last), so that about that many
//! remain, and both inputs of every neighbouring pair where a curve starts or ends (the
//! mechanism assembles at one and not the other, or a centre changes between finite, at
//! infinity and undefined), so gaps and branch ends stay in place. Collected from the rows of
//! an analysis as they come ([`DrawnBuilder`]), so a sweep of any length is drawn from a
//! bounded sample.

use crate::analysis::{walk_order, AnalysedRow, Analysis};
use crate::kinematics::icr::Icr;

/// Inputs drawn per curve at most (a plot is some 1000 pixels wide), and frames of the viewer.
pub const MAX_DRAWN_INPUTS: usize = 4000;

/// One drawn input of an analysis.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DrawnRow {
    /// Index of the input in the request.
    pub k: usize,
    /// The input, radians.
    pub phi: f64,
    /// The pose (the whole mechanism's coordinates).
    pub x: Vec<f64>,
    /// Whether the pose lies on the branch of the initial configuration.
    pub assembled: bool,
    /// 1/2 |Phi|^2 at the pose.
    pub residual: f64,
    /// The requested centres, each in its frame.
    pub centres: Vec<Icr>,
    /// The same centres in the ground's frame.
    pub ground_centres: Vec<Icr>,
}

impl DrawnRow {
    fn copy_from(&mut self, r: &AnalysedRow) {
        self.k = r.k;
        self.phi = r.phi;
        self.x.clear();
        self.x.extend_from_slice(r.x);
        self.assembled = r.assembled;
        self.residual = r.residual;
        self.centres.clear();
        self.centres.extend_from_slice(r.centres);
        self.ground_centres.clear();
        self.ground_centres.extend_from_slice(r.ground_centres);
    }
}

/// The drawn inputs of an analysis, in increasing input order.
#[derive(Debug, Clone, PartialEq)]
pub struct Drawn {
    /// The drawn rows (increasing input; equal inputs once).
    pub rows: Vec<DrawnRow>,
    /// Distinct input values of the analysis, and those of them that assembled.
    pub distinct_inputs: usize,
    /// Distinct input values that assembled.
    pub distinct_assembled: usize,
}

impl Drawn {
    /// The drawn inputs of a stored analysis.
    pub fn of(analysis: &Analysis) -> Drawn {
        let mut b = DrawnBuilder::new(&analysis.sweep.phi);
        for k in walk_order(&analysis.sweep.phi) {
            b.add(&analysis.row(k));
        }
        b.finish()
    }
}

/// Where a curve starts or ends between two neighbouring inputs.
fn breaks(a: &DrawnRow, b: &AnalysedRow) -> bool {
    a.assembled != b.assembled
        || a.centres
            .iter()
            .zip(b.centres)
            .any(|(p, q)| std::mem::discriminant(p) != std::mem::discriminant(q))
}

/// Collects the [`Drawn`] rows of an analysis from its rows handed over in the order of
/// [`walk_order`]: a row is kept when its rank (its place in increasing input order) is a
/// multiple of the stride or the last, and together with its neighbour in that order where
/// the two break a curve. The neighbour of a row is the walk's previous row, except for the
/// first row of the walk upwards, whose neighbour is the first of the walk downwards.
#[derive(Debug, Clone)]
pub struct DrawnBuilder {
    n: usize,
    /// Inputs below 0 (the walk downwards).
    split: usize,
    stride: usize,
    down_seen: usize,
    up_seen: usize,
    /// Kept rows with their ranks (a row may be pushed twice; deduplicated at the end).
    kept: Vec<(usize, DrawnRow)>,
    /// The previous row of the walk and the first row of the walk downwards (reused buffers).
    prev: Option<(usize, DrawnRow)>,
    junction: Option<(usize, DrawnRow)>,
    assembled: usize,
    /// Neighbours with equal inputs, and of them those that assembled.
    duplicates: usize,
    duplicates_assembled: usize,
}

impl DrawnBuilder {
    /// A builder for an analysis of the inputs `phi` (radians).
    pub fn new(phi: &[f64]) -> DrawnBuilder {
        let n = phi.len();
        DrawnBuilder {
            n,
            split: phi.iter().filter(|&&p| p < 0.0).count(),
            stride: if n <= MAX_DRAWN_INPUTS {
                1
            } else {
                n.div_ceil(MAX_DRAWN_INPUTS)
            },
            down_seen: 0,
            up_seen: 0,
            kept: Vec::new(),
            prev: None,
            junction: None,
            assembled: 0,
            duplicates: 0,
            duplicates_assembled: 0,
        }
    }

    /// The next row in walk order.
    pub fn add(&mut self, row: &AnalysedRow) {
        let down = row.phi < 0.0;
        let rank = if down {
            self.down_seen += 1;
            self.split - self.down_seen
        } else {
            self.up_seen += 1;
            self.split + self.up_seen - 1
        };
        if row.assembled {
            self.assembled += 1;
        }
        // The neighbour in increasing input order already seen.
        let neighbour = if !down && self.up_seen == 1 {
            self.junction.as_ref()
        } else {
            self.prev.as_ref()
        };
        let mut keep = rank % self.stride == 0 || rank + 1 == self.n;
        if let Some((r, p)) = neighbour {
            if breaks(p, row) {
                keep = true;
                self.kept.push((*r, p.clone()));
            }
            if p.phi == row.phi {
                self.duplicates += 1;
                if row.assembled {
                    self.duplicates_assembled += 1;
                }
            }
        }
        // This row becomes the previous one (its buffers reused).
        let prev = self.prev.get_or_insert_with(Default::default);
        prev.0 = rank;
        prev.1.copy_from(row);
        if down && self.down_seen == 1 {
            self.junction = Some(prev.clone());
        }
        if keep {
            self.kept.push(prev.clone());
        }
    }

    /// The drawn rows in increasing input order.
    pub fn finish(self) -> Drawn {
        let mut kept = self.kept;
        kept.sort_by_key(|(rank, _)| *rank);
        kept.dedup_by_key(|(rank, _)| *rank);
        let mut rows: Vec<DrawnRow> = kept.into_iter().map(|(_, r)| r).collect();
        rows.dedup_by(|a, b| a.phi == b.phi);
        Drawn {
            rows,
            distinct_inputs: self.n - self.duplicates,
            distinct_assembled: self.assembled - self.duplicates_assembled,
        }
    }
}
