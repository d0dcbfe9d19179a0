//! One integration-test binary (short link times on small machines); one module per subject.

// Tests index poses and inputs by the subscripts of the equations they check.
#![allow(clippy::needless_range_loop)]

mod common;

mod actuators;
mod alloc_free;
mod answers;
mod api;
mod bad_input;
mod builder;
mod campaign;
mod cli;
mod docs;
mod four_poses;
mod fuzz;
mod gradients;
mod homotopy;
mod icr;
mod jacobians;
mod kinematics;
mod mutants;
mod nine_point;
mod optimizers;
mod result_sets;
mod second_order;
mod slides;
mod straight_line;
mod streaming;
mod synthesis;
mod timed_path;
mod units;
