//! A sweep allocates nothing once its buffers exist: a counting allocator (per thread, so
//! parallel tests do not interfere) proves it for both paper mechanisms, centres included,
//! and for an objective evaluation with its gradient.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use centrode::analysis::CentreSweep;
use centrode::optim::Penalty;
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
