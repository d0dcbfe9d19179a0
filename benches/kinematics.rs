//! Criterion benchmarks of the kernels synthesis spends its time in (the same cases as
//! `centrode bench`): one position solve, 360-step sweeps with their centres, an analysis
//! against its own sweep, objective and objective-plus-gradient evaluations, and batches of
//! 1024 candidates on 1 and 2 threads.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};

mod fixtures;

use centrode::analysis::CentreSweep;
use centrode::kinematics::Sweeper;
use centrode::synthesis::Evaluator;
use fixtures::{candidates, mechanism, mechanism_and_centres, revolution, synthesis};

fn centre_sweep(name: &str) -> CentreSweep {
    let (m, pairs) = mechanism_and_centres(name);
    CentreSweep::new(&m, &pairs, &revolution())
}

fn position_solve(c: &mut Criterion) {
    let four = mechanism("paper_fourbar.toml");
    let mut sw = Sweeper::new(&four);
    let x0 = four.initial_coordinates();
    let mut x = x0.clone();
    c.bench_function("position solve (Newton), paper four-bar", |b| {
        b.iter(|| {
            x.copy_from_slice(&x0);
            sw.solver.newton(&sw.cs, &mut x, &x0, 1f64.to_radians(), 8)
        })
    });
}

fn sweeps(c: &mut Criterion) {
    let mut g = c.benchmark_group("sweep of 360 inputs with centres");
    g.throughput(Throughput::Elements(360));
    for name in ["paper_fourbar.toml", "paper_sixbar.toml"] {
        let mut s = centre_sweep(name);
        g.bench_function(BenchmarkId::from_parameter(name), |b| b.iter(|| s.run()));
    }
    g.finish();
}

/// Side by side with the `four-bar` crate's closed-form coupler curve (360 points, no centre):
/// centrode's sweep of the paper's four-bar, with the coupler's centre at every step.
fn against_four_bar_crate(c: &mut Criterion) {
    let mut g = c.benchmark_group("four-bar, 360 input steps");
    g.throughput(Throughput::Elements(360));
    let mut s = centre_sweep("paper_fourbar.toml");
    g.bench_function("centrode sweep with the coupler centre", |b| {
        b.iter(|| s.run())
    });
    // The own baseline: the same sweep step by step (no batch of four inputs per pass).
    let mut steps = centre_sweep("paper_fourbar.toml");
    steps.settings_mut().batch_closed_form = false;
    g.bench_function("centrode step by step with the coupler centre", |b| {
        b.iter(|| steps.run())
    });
    let fb = four_bar::FourBar::example();
    g.bench_function("four-bar crate curve(360)", |b| b.iter(|| fb.curve(360)));
    g.finish();
}

/// `analysis::analyze` against its own sweep: the crank-rocker over 360 inputs with the
/// coupler's centre, so the analysis' share beyond the sweep shows.
fn analysis(c: &mut Criterion) {
    use centrode::analysis::{analyze, Analysis, AnalysisRequest, Analyzer};
    let mut g = c.benchmark_group("analysis of 360 inputs, crank-rocker, 1 centre");
    g.throughput(Throughput::Elements(360));
    let (m, pairs) = mechanism_and_centres("crank_rocker.toml");
    let mut request = AnalysisRequest {
        phi: revolution(),
        ..AnalysisRequest::default()
    };
    for &(b, r) in &pairs {
        request = request.with_centre(b, r);
    }
    let mut s = CentreSweep::new(&m, &pairs, &revolution());
    g.bench_function("sweep with the centre (CentreSweep)", |b| {
        b.iter(|| s.run())
    });
    g.bench_function("analyze", |b| b.iter(|| analyze(&m, &request)));
    let mut analyzer = Analyzer::new(&m);
    let mut out = Analysis::default();
    g.bench_function("Analyzer::analyze_into, reused", |b| {
        b.iter(|| analyzer.analyze_into(&request, &mut out))
    });
    g.finish();
    // Many designs at once: 1000 crank-rockers around the file's (coordinates moved by up to
    // 0.5 mm), the same 360 inputs.
    let x0 = m.initial_coordinates();
    let designs: Vec<f64> = (0..1000)
        .flat_map(|d| {
            x0.iter()
                .enumerate()
                .map(move |(i, v)| v + 0.5 * ((d * 13 + i * 7) as f64).sin())
                .collect::<Vec<_>>()
        })
        .collect();
    let mut g = c.benchmark_group("paths of 1000 crank-rocker designs x 360 inputs");
    g.throughput(Throughput::Elements(360_000));
    g.sample_size(10);
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        g.bench_function(format!("{threads} thread(s)"), |b| {
            b.iter(|| pool.install(|| centrode::analysis::paths(&m, &designs, &request.phi)))
        });
    }
    g.finish();
}

/// Equal work against the `four-bar` crate: its own example crank-rocker
/// (`FourBar::example()`: ground 90, crank 35, coupler 70, rocker 70, coupler point 45 at 30
/// degrees) over its own 360 inputs (0, 1, ..., 359 degrees of the crank), built in centrode
/// from the crate's pose at the first input. Both are checked first to give the same coupler
/// points (to 1e-9 of the size). The crate computes positions only; centrode's sweep gives
/// positions and velocities of every point, and with the coupler's centre, that too.
fn equal_work_against_four_bar_crate(c: &mut Criterion) {
    use centrode::kinematics::MechanismBuilder;
    use four_bar::mech::CurveGen;
    let fb = four_bar::FourBar::example();
    let [p1, p2, p3, p4, p5] = fb.pos(0.0).expect("the example assembles at 0");
    let m = MechanismBuilder::new()
        .fixed("A", p1[0], p1[1])
        .fixed("D", p2[0], p2[1])
        .point("B", p3[0], p3[1])
        .point("C", p4[0], p4[1])
        .point("P", p5[0], p5[1])
        .body("ground", ["A", "D"])
        .body("crank", ["A", "B"])
        .body("coupler", ["B", "C", "P"])
        .body("rocker", ["D", "C"])
        .drive_relative("crank", "ground")
        .build()
        .expect("the crate's example is a mechanism");
    let phis: Vec<f64> = (0..360)
        .map(|n| n as f64 * (std::f64::consts::TAU / 360.0))
        .collect();
    let (coupler, ground) = (
        m.body_index("coupler").unwrap(),
        m.body_index("ground").unwrap(),
    );
    let mut plain = CentreSweep::new(&m, &[], &phis);
    let mut centre = CentreSweep::new(&m, &[(coupler, ground)], &phis);
    plain.run();
    let curve = fb.curve(360);
    let p = m.point_index("P").unwrap();
    assert_eq!(curve.len(), 360, "the crate's curve covers the full turn");
    for (k, q) in curve.iter().enumerate() {
        let x = plain.sweep.pose(k);
        let d = ((x[2 * p] - q[0]).powi(2) + (x[2 * p + 1] - q[1]).powi(2)).sqrt();
        assert!(
            d <= 1e-9 * 90.0,
            "input {k}: centrode and the crate differ by {d}"
        );
    }
    let mut g = c.benchmark_group("four-bar crate's crank-rocker, 360 inputs (equal work)");
    g.throughput(Throughput::Elements(360));
    g.bench_function("four-bar crate curve(360), positions", |b| {
        b.iter(|| fb.curve(360))
    });
    g.bench_function("centrode sweep, positions and velocities", |b| {
        b.iter(|| plain.run())
    });
    g.bench_function("centrode sweep with the coupler centre", |b| {
        b.iter(|| centre.run())
    });
    let mut sweeper = centrode::kinematics::sweep::Sweeper::new(&m);
    let mut x = vec![0.0; 360 * m.initial_coordinates().len()];
    let mut assembled = vec![false; 360];
    g.bench_function("centrode positions (Sweeper::run_positions)", |b| {
        b.iter(|| sweeper.run_positions(&phis, &mut x, &mut assembled))
    });
    g.finish();
}

fn objectives(c: &mut Criterion) {
    let mut g = c.benchmark_group("objective");
    for name in ["knee_fourbar.toml", "knee_sixbar.toml"] {
        let sp = synthesis(name);
        let z = sp.initial_design();
        let mut ev = Evaluator::new(&sp);
        g.bench_function(BenchmarkId::new("value", name), |b| {
            b.iter(|| ev.objective(&z))
        });
        let mut grad = vec![0.0; sp.n()];
        g.bench_function(BenchmarkId::new("value and gradient", name), |b| {
            b.iter(|| ev.objective_and_gradient(&z, &mut grad))
        });
    }
    g.finish();
}

fn batches(c: &mut Criterion) {
    let mut g = c.benchmark_group("batch of 1024 candidates");
    g.throughput(Throughput::Elements(1024));
    g.sample_size(10);
    for name in ["knee_fourbar.toml", "knee_sixbar.toml"] {
        let sp = synthesis(name);
        let cands = candidates(&sp, 1024);
        for threads in [1, 2] {
            // The pool is started once; its threads stay awake from one batch to the next.
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            g.bench_function(
                BenchmarkId::new(name, format!("{threads} thread(s)")),
                |b| b.iter(|| pool.install(|| centrode::synthesis::objectives(&sp, &cands))),
            );
        }
    }
    g.finish();
}

/// Every solution by homotopy continuation: systems with known counts (Katsura-6: 64 paths,
/// cyclic-5: 120) and Burmester's five poses (6 paths from the generic member, and the
/// analyses of the 12 four-bars), on 1 and 2 threads.
fn homotopy(c: &mut Criterion) {
    use centrode::homotopy::{families, solve, SolveSettings};
    let mut g = c.benchmark_group("homotopy");
    g.sample_size(10);
    let settings = SolveSettings::default();
    for (name, system) in [
        ("katsura-6 (64 paths)", families::katsura(6)),
        ("cyclic-5 (120 paths)", families::cyclic(5)),
    ] {
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            g.bench_function(
                BenchmarkId::new(name, format!("{threads} thread(s)")),
                |b| b.iter(|| pool.install(|| solve(&system, &settings).unwrap())),
            );
        }
    }
    let p = centrode::problem::Problem::load(&crate::fixtures::shipped("motion_five_poses.toml"))
        .unwrap();
    let sp = p.synthesis().unwrap();
    let t = &sp.targets()[0];
    let poses: [centrode::synthesis::burmester::Pose; 5] =
        std::array::from_fn(|k| centrode::synthesis::burmester::Pose {
            point: t.points[k],
            angle: t.angles[k],
        });
    g.bench_function("burmester five poses (6 paths) and 12 four-bars", |b| {
        b.iter(|| {
            let d = centrode::synthesis::burmester::five_pose_dyads(&poses, 1).unwrap();
            centrode::synthesis::burmester::four_bars(&poses, &d.dyads)
        })
    });
    g.finish();
}

/// Nine-point path synthesis: every four-bar through nine points of the crank-rocker's
/// coupler curve (problems/path_nine_points.toml) by the parameter homotopy from the kept
/// generic start (1442 paths), with the analyses of the real ones, on the machine's threads.
fn nine_point(c: &mut Criterion) {
    use centrode::synthesis::nine_point::{generic_start, nine_point_four_bars};
    let p = centrode::problem::Problem::load(&crate::fixtures::shipped("path_nine_points.toml"))
        .unwrap();
    let sp = p.synthesis().unwrap();
    let t = &sp.targets()[0];
    let points: [centrode::numeric::planar::Vec2; 9] = std::array::from_fn(|k| t.points[k]);
    let start = generic_start();
    let mut g = c.benchmark_group("nine-point");
    g.sample_size(10);
    g.sampling_mode(criterion::SamplingMode::Flat);
    g.bench_function(
        format!(
            "nine points, 1442 paths, {} thread(s)",
            rayon::current_num_threads()
        ),
        |b| b.iter(|| nine_point_four_bars(&points, start, &Default::default()).unwrap()),
    );
    g.finish();
}

criterion_group!(
    benches,
    homotopy,
    nine_point,
    position_solve,
    sweeps,
    against_four_bar_crate,
    equal_work_against_four_bar_crate,
    analysis,
    objectives,
    batches
);
criterion_main!(benches);
