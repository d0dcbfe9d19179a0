//! A sweep allocates nothing once its buffers exist: a counting allocator (per thread, so
//! parallel tests do not interfere) proves it for both paper mechanisms, centres included,
//! for an objective evaluation with its gradient, and for a streamed analysis per input.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use centrode::analysis::CentreSweep;
use centrode::optim::Penalty;
use centrode::report::drawn::MAX_DRAWN_INPUTS;
use centrode::synthesis::Evaluator;

use crate::common::{mechanism_and_centres, revolution, synthesis};

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations(f: impl FnOnce()) -> u64 {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

#[test]
fn the_counter_counts() {
    assert_eq!(allocations(|| drop(std::hint::black_box(vec![1u8; 16]))), 1);
}

#[test]
fn sweeps_with_centres_allocate_nothing() {
    for name in ["paper_fourbar.toml", "paper_sixbar.toml"] {
        let (m, pairs) = mechanism_and_centres(name);
        let mut s = CentreSweep::new(&m, &pairs, &revolution());
        s.run(); // buffers grow to the number of inputs
        let n = allocations(|| {
            for _ in 0..3 {
                std::hint::black_box(s.run());
            }
        });
        assert_eq!(n, 0, "{name}: {n} allocations in three sweeps");
    }
}

#[test]
fn objective_and_gradient_evaluations_allocate_nothing() {
    for name in ["knee_fourbar.toml", "knee_sixbar.toml"] {
        let sp = synthesis(name);
        let mut ev = Evaluator::new(&sp);
        let z = sp.initial_design();
        let mut g = vec![0.0; sp.n()];
        ev.objective_and_gradient(&z, &mut g);
        let n = allocations(|| {
            std::hint::black_box(ev.objective(&z));
            std::hint::black_box(ev.objective_and_gradient(&z, &mut g));
        });
        assert_eq!(n, 0, "{name}: {n} allocations");
        // The residual vector and its Jacobian too (LM and SQP evaluate them).
        let m = ev.n_penalized_residuals();
        let (mut r, mut jac) = (vec![0.0; m], vec![0.0; m * sp.n()]);
        ev.penalized_residuals(&z, &mut r, Some(&mut jac));
        let n = allocations(|| {
            std::hint::black_box(ev.penalized_residuals(&z, &mut r, Some(&mut jac)));
        });
        assert_eq!(n, 0, "{name}: {n} allocations in a residual evaluation");
    }
}

#[test]
fn a_streamed_analysis_allocates_per_sweep_not_per_input() {
    // The table is formatted into one buffer, the summary and the drawn inputs are collected
    // on the way: a hundred times the inputs (all drawn rows kept either way, none at
    // infinity) cost the same allocations, beyond the drawn rows kept.
    for name in ["paper_fourbar.toml", "paper_sixbar.toml"] {
        let (m, pairs) = mechanism_and_centres(name);
        let count = |step: f64| {
            let mut r = centrode::analysis::AnalysisRequest::degrees(0.0, 360.0, step);
            r.centres = pairs.clone();
            let dir = tempfile::tempdir().unwrap();
            let mut sink = std::io::sink();
            let columns = centrode::report::CsvColumns {
                velocities: true,
                angles: true,
            };
            allocations(|| {
                let s = centrode::report::stream_analysis(
                    Some((&mut sink, dir.path())),
                    &m,
                    &r,
                    columns,
                )
                .unwrap();
                std::hint::black_box(s);
            })
        };
        // 361 and 36 001 inputs; the second draws 4000 of them, the first all, each drawn
        // row three buffers (pose, centres in their frames and in the ground's).
        let (few, many) = (count(1.0), count(0.01));
        let drawn_extra = 3 * (MAX_DRAWN_INPUTS + 16 - 361) as u64;
        assert!(
            many <= few + drawn_extra,
            "{name}: {few} allocations for 361 inputs, {many} for 36 001"
        );
    }
}

#[test]
fn the_rows_of_a_streamed_analysis_allocate_nothing() {
    for name in ["paper_fourbar.toml", "paper_sixbar.toml"] {
        let (m, pairs) = mechanism_and_centres(name);
        let count = |step: f64| {
            let mut r = centrode::analysis::AnalysisRequest::degrees(-180.0, 180.0, step)
                .with_accelerations();
            r.centres = pairs.clone();
            r.frames = vec![Some(1); pairs.len()];
            allocations(|| {
                let _ = centrode::analysis::analyze_streamed(&m, &r, |row| {
                    std::hint::black_box(row);
                    std::ops::ControlFlow::Continue(())
                });
            })
        };
        let (few, many) = (count(1.0), count(0.01));
        assert_eq!(few, many, "{name}: allocations for 361 and 36 001 inputs");
    }
}
