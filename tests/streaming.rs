//! The streamed analysis (`analyze_streamed`, `report::stream_analysis`, what `centrode
//! analyze` writes) against the stored one: the same table byte for byte, the same summary,
//! the same drawn inputs, in any order of inputs.

use std::ops::ControlFlow;

use centrode::analysis::{analyze, analyze_streamed, AnalysisRequest, InputSpeed};
use centrode::report::drawn::{Drawn, MAX_DRAWN_INPUTS};
use centrode::report::{analysis_csv, stream_analysis, CsvColumns};
use centrode::Mechanism;

use crate::common::{fourbar_with_b, limited_sixbar, load_request, mech_request};

const ALL: CsvColumns = CsvColumns {
    velocities: true,
    angles: true,
};

/// Streams `request` and checks the table, the summary and the drawn inputs against the
/// stored analysis.
fn same_as_stored(name: &str, m: &Mechanism, request: &AnalysisRequest, columns: CsvColumns) {
    let stored = analyze(m, request);
    let dir = tempfile::tempdir().unwrap();
    let mut table = Vec::new();
    let streamed = stream_analysis(Some((&mut table, dir.path())), m, request, columns).unwrap();
    let expected = analysis_csv(m, request, &stored, columns);
    assert!(
        table == expected,
        "{name}: the streamed table differs from the stored one"
    );
    assert_eq!(streamed.summary, stored.summary_of(m), "{name}: summary");
    assert_eq!(streamed.drawn, Drawn::of(&stored), "{name}: drawn inputs");
    let without_table = stream_analysis(None, m, request, columns).unwrap();
    assert_eq!(without_table, streamed, "{name}: without the table");
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "{name}: nothing left in the spool's folder"
    );
}

#[test]
fn every_shipped_problem_streams_the_table_of_its_stored_analysis() {
    for name in [
        "chebyshev.toml",
        "crank_rocker.toml",
        "function_fourbar.toml",
        "hoeken.toml",
        "knee_fourbar.toml",
        "knee_sixbar.toml",
        "motion_fourbar.toml",
        "paper_fourbar.toml",
        "paper_sixbar.toml",
        "path_case2.toml",
        "path_case3.toml",
        "watt.toml",
        "slider_crank.toml",
        "whitworth.toml",
        "knee_slot.toml",
    ] {
        let (m, r) = load_request(name);
        same_as_stored(name, &m, &r, CsvColumns::default());
        let mut with_everything = r.clone().with_accelerations();
        with_everything.input_speed = Some(InputSpeed {
            speed: 2.0,
            acceleration: -0.5,
        });
        same_as_stored(name, &m, &with_everything, ALL);
    }
}

#[test]
fn gaps_frames_lists_and_long_ranges_stream_as_stored() {
    // Branch ends and reassembly beyond gaps, on both sides of phi = 0.
    let (m, r) = mech_request(&fourbar_with_b(
        5.0,
        "{ from = -180.0, to = 180.0, step = 0.05 }",
    ));
    assert!(r.phi.len() > MAX_DRAWN_INPUTS);
    let stored = analyze(&m, &r);
    let s = stored.summary();
    assert!(s.assembled < s.inputs && s.assembled > 0, "{s:?}");
    same_as_stored("four-bar with gaps", &m, &r, ALL);
    // A six-bar with limit positions (loop closure), its centre in a moving frame.
    let (m, r) = load_request("paper_sixbar.toml");
    let limited = limited_sixbar();
    let mut fine = AnalysisRequest::degrees(-180.0, 180.0, 0.25).with_centre_in(5, 3, Some(5));
    fine.centres.push((2, 0));
    fine.frames.push(None);
    same_as_stored("limited six-bar", &limited, &fine, ALL);
    same_as_stored("paper six-bar", &m, &fine.clone().with_accelerations(), ALL);
    // Inputs all below 0, and a list in no order with a repeated input.
    let below = AnalysisRequest {
        centres: r.centres.clone(),
        ..AnalysisRequest::degrees(-200.0, -20.0, 0.5)
    };
    same_as_stored("below 0", &m, &below, ALL);
    let list = AnalysisRequest {
        phi: [30.0, -10.0, 50.0, 0.0, -0.0, -30.0, 179.0, -179.0, 30.0]
            .iter()
            .map(|d: &f64| d.to_radians())
            .collect(),
        centres: r.centres.clone(),
        ..AnalysisRequest::default()
    };
    same_as_stored("a list", &m, &list, ALL);
    same_as_stored("no input", &m, &AnalysisRequest::default(), ALL);
}

#[test]
fn rows_come_in_walk_order_and_the_stream_stops_when_asked() {
    let (m, _) = load_request("paper_fourbar.toml");
    let r = AnalysisRequest::degrees(-10.0, 10.0, 1.0);
    let mut seen = Vec::new();
    let flow = analyze_streamed(&m, &r, |row| {
        seen.push(row.k);
        ControlFlow::Continue(())
    });
    assert_eq!(flow, ControlFlow::Continue(()));
    let expected: Vec<usize> = (0..10).rev().chain(10..21).collect();
    assert_eq!(seen, expected);
    assert_eq!(seen, centrode::analysis::walk_order(&r.phi));
    let mut count = 0;
    let flow = analyze_streamed(&m, &r, |_| {
        count += 1;
        if count == 5 {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    });
    assert_eq!((flow, count), (ControlFlow::Break(()), 5));
}

#[test]
fn long_sweeps_are_drawn_thinned_but_with_every_gap() {
    let (m, r) = mech_request(&fourbar_with_b(
        5.0,
        "{ from = -180.0, to = 180.0, step = 0.01 }",
    ));
    let n = r.phi.len();
    let stored = analyze(&m, &r);
    let drawn = Drawn::of(&stored);
    let rows = &drawn.rows;
    assert!(rows.len() <= MAX_DRAWN_INPUTS + 16, "{}", rows.len());
    assert!(rows.len() >= MAX_DRAWN_INPUTS / 2, "{}", rows.len());
    assert!(rows.windows(2).all(|w| w[0].phi < w[1].phi), "increasing");
    assert_eq!((rows[0].k, rows[rows.len() - 1].k), (0, n - 1));
    let s = &stored.sweep;
    let mut sides = 0;
    for k in 1..n {
        if s.assembled[k] != s.assembled[k - 1] {
            sides += 2;
            for side in [k - 1, k] {
                assert!(rows.iter().any(|row| row.k == side), "both sides of a gap");
            }
        }
    }
    assert!(sides >= 4, "the sweep has gaps ({sides} sides)");
    assert_eq!(drawn.distinct_inputs, n);
    assert_eq!(
        drawn.distinct_assembled,
        s.assembled.iter().filter(|&&a| a).count()
    );
}
