//! `centrode bench`: throughput of the kernels synthesis spends its time in, on the shipped
//! problems (read from `--problems`, `problems/` by default): one position solve, input sweeps
//! with their centres, objective and gradient evaluations, and candidate batches on 1 and on N
//! threads, with this machine's own 2-thread ceiling and steal time. The criterion benchmarks
//! in `benches/` measure the same cases.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};

use centrode::analysis::CentreSweep;
use centrode::kinematics::{Mechanism, Sweeper};
use centrode::optim::statistics::median;
use centrode::problem::Problem;
use centrode::synthesis::{objectives, Evaluator, SynthesisProblem};

/// The shipped problems, from a directory.
struct Shipped<'a> {
    dir: &'a Path,
}

impl Shipped<'_> {
    fn load(&self, name: &str) -> Result<Problem> {
        let path: PathBuf = self.dir.join(name);
        Problem::load(&path).with_context(|| {
            format!(
                "bench runs on the shipped problems; {} is missing (run from the repository, or give --problems DIR)",
                path.display()
            )
        })
    }

    fn mechanism(&self, name: &str) -> Result<(Mechanism, Vec<(usize, usize)>)> {
        let p = self.load(name)?;
        let m = p.mechanism()?;
        let r = p.analysis_request(&m)?;
        Ok((m, r.centres))
    }

    fn synthesis(&self, name: &str) -> Result<SynthesisProblem> {
        Ok(self.load(name)?.synthesis()?)
    }
}

/// 360 inputs of one degree, -180 to 179.
fn revolution() -> Vec<f64> {
    (0..360).map(|k| (k as f64 - 180.0).to_radians()).collect()
}

/// Mean seconds per call of `f`, repeated for at least `seconds` (and 3 calls).
fn time(seconds: f64, mut f: impl FnMut() -> f64) -> f64 {
    let mut sink = 0.0;
    sink += f();
    let t = Instant::now();
    let mut n = 0u64;
    while n < 3 || t.elapsed().as_secs_f64() < seconds {
        sink += f();
        n += 1;
    }
    std::hint::black_box(sink);
    t.elapsed().as_secs_f64() / n as f64
}

/// A pool of one thread and a pool of `threads`.
fn one_and_many(threads: usize) -> Result<[rayon::ThreadPool; 2]> {
    let pools = [1, threads].map(|t| rayon::ThreadPoolBuilder::new().num_threads(t).build());
    let [Ok(one), Ok(many)] = pools else {
        anyhow::bail!("cannot start a thread pool of {threads} threads");
    };
    Ok([one, many])
}

/// Runs `a` and `b` in alternating rounds, the order swapped every round, for `seconds` in all
/// and at least 5 rounds, so that the drifting speed of a shared virtual machine affects both
/// alike: what each returned (its times), round by round.
fn alternating<T>(
    seconds: f64,
    mut a: impl FnMut() -> T,
    mut b: impl FnMut() -> T,
) -> (Vec<T>, Vec<T>) {
    let (mut ta, mut tb) = (Vec::new(), Vec::new());
    let start = Instant::now();
    while ta.len() < 5 || start.elapsed().as_secs_f64() < seconds {
        if ta.len() % 2 == 0 {
            ta.push(a());
            tb.push(b());
        } else {
            tb.push(b());
            ta.push(a());
        }
    }
    (ta, tb)
}

/// The median of `a[r] / b[r]` over the rounds r.
fn median_ratio(a: &[f64], b: &[f64]) -> f64 {
    let mut r: Vec<f64> = a.iter().zip(b).map(|(x, y)| x / y).collect();
    median(&mut r)
}

/// Seconds per batch on 1 and on N threads (medians over alternating rounds) and the median
/// over rounds of the ratio of the two, for batches that run on an awake pool (right after
/// another batch, as batches run back to back) and for the first batch after the pool sat idle.
#[derive(Debug, Clone, Copy)]
struct BatchTimes {
    awake: [f64; 2],
    awake_speedup: f64,
    cold: [f64; 2],
    cold_speedup: f64,
}

/// Batches on 1 and on `threads` threads in alternating rounds for about 2 `seconds`. A round
/// on a pool runs two batches back to back: the first starts on threads that slept through
/// the other pool's round (on a virtual machine the idle core must first be woken, and it may
/// run slower for a while), the second on threads that are awake.
fn alternating_batches(
    sp: &SynthesisProblem,
    cands: &[Vec<f64>],
    threads: usize,
    seconds: f64,
) -> Result<BatchTimes> {
    let [one, many] = one_and_many(threads)?;
    let run = |pool: &rayon::ThreadPool| {
        pool.install(|| {
            let batch = || {
                let t = Instant::now();
                std::hint::black_box(objectives(sp, cands));
                t.elapsed().as_secs_f64()
            };
            let cold = batch();
            (cold, batch())
        })
    };
    run(&one);
    run(&many);
    let (r1, rn) = alternating(2.0 * seconds, || run(&one), || run(&many));
    let split = |r: &[(f64, f64)]| -> (Vec<f64>, Vec<f64>) { r.iter().copied().unzip() };
    let ((mut c1, mut a1), (mut cn, mut an)) = (split(&r1), split(&rn));
    Ok(BatchTimes {
        awake_speedup: median_ratio(&a1, &an),
        cold_speedup: median_ratio(&c1, &cn),
        awake: [median(&mut a1), median(&mut an)],
        cold: [median(&mut c1), median(&mut cn)],
    })
}

/// One dependent chain of divisions: latency-bound, it leaves the core's execution ports
/// mostly idle.
fn dependent_divisions(n: u64) -> f64 {
    let mut x = 1.0;
    for _ in 0..std::hint::black_box(n) {
        x = x / 1.000_000_1 + 1e-12;
    }
    x
}

/// 24 independent chains of multiply-adds (in registers): throughput-bound, it keeps the
/// ports busy.
fn independent_multiply_adds(n: u64) -> f64 {
    let mut a: [f64; 24] = std::array::from_fn(|j| j as f64);
    for _ in 0..std::hint::black_box(n) {
        for v in a.iter_mut() {
            *v = *v * 0.999_999 + 1e-9;
        }
    }
    a.iter().sum()
}

/// The machine's own ceiling for `threads` threads: the same register-only arithmetic (nothing
/// shared, no memory traffic) timed on a pool of one thread and on every thread of a pool of
/// `threads` at once (as the batches run), `threads` times the ratio of the time alone to the
/// slowest thread's; the median over alternating rounds for about `seconds`.
/// [latency-bound, throughput-bound]: virtual cores that share a physical core's execution
/// units, or a busy host, scale the second less.
pub fn machine_ceiling(threads: usize, seconds: f64) -> Result<[f64; 2]> {
    let [one, many] = one_and_many(threads)?;
    let kernels = [
        dependent_divisions as fn(u64) -> f64,
        independent_multiply_adds,
    ];
    Ok(kernels.map(|kernel| {
        let timed = |n: u64| {
            let t = Instant::now();
            std::hint::black_box(kernel(n));
            t.elapsed().as_secs_f64()
        };
        // About 100 ms per run.
        timed(1 << 16);
        let probe = 1 << 20;
        let n = ((0.1 / timed(probe).max(1e-9)) * probe as f64).max(1.0) as u64;
        let alone = || one.install(|| timed(n));
        let together = || many.broadcast(|_| timed(n)).into_iter().fold(0.0, f64::max);
        let (t1, tn) = alternating(seconds, alone, together);
        threads as f64 * median_ratio(&t1, &tn)
    }))
}

/// Linux's CPU time counters (the first line of /proc/stat, clock ticks over all CPUs):
/// (stolen by the hypervisor, busy including stolen). None where they cannot be read.
pub fn cpu_ticks() -> Option<(u64, u64)> {
    let text = std::fs::read_to_string("/proc/stat").ok()?;
    let fields: Vec<u64> = text
        .lines()
        .next()?
        .split_whitespace()
        .skip(1)
        .map(|t| t.parse().ok())
        .collect::<Option<_>>()?;
    // user nice system idle iowait irq softirq steal ...
    let [user, nice, system, _idle, _iowait, irq, softirq, steal] = *fields.get(..8)? else {
        return None;
    };
    Some((steal, user + nice + system + irq + softirq + steal))
}

/// The share of the CPU time wanted between two [`cpu_ticks`] readings that the hypervisor
/// gave to others (steal time); None without readings or ticks.
pub fn steal_share(before: Option<(u64, u64)>, after: Option<(u64, u64)>) -> Option<f64> {
    let ((s0, t0), (s1, t1)) = (before?, after?);
    (t1 > t0).then(|| s1.saturating_sub(s0) as f64 / (t1 - t0) as f64)
}

/// One line of the benchmark table.
#[derive(Debug, Clone)]
pub struct Line {
    pub case: String,
    pub time: f64,
    pub per: &'static str,
    pub throughput: f64,
    pub unit: &'static str,
}

/// Speed-ups of N threads over one on a batch problem's candidate batches.
#[derive(Debug, Clone)]
pub struct Speedup {
    pub problem: String,
    /// Batches on awake pools.
    pub awake: f64,
    /// First batches after the pools sat idle.
    pub cold: f64,
}

/// Runs every case; `threads` is the larger thread count of the batch cases. Returns the
/// lines and, per batch problem, the speed-ups of `threads` threads over one.
pub fn run(dir: &Path, threads: usize, seconds: f64) -> Result<(Vec<Line>, Vec<Speedup>)> {
    let shipped = Shipped { dir };
    let mut lines = Vec::new();
    // One position solve: Newton from the pose at phi = 0 to phi = 1 degree.
    let (four, _) = shipped.mechanism("paper_fourbar.toml")?;
    {
        let mut sw = Sweeper::new(&four);
        let x0 = four.initial_coordinates();
        let mut x = x0.clone();
        let t = time(seconds, || {
            x.copy_from_slice(&x0);
            let o = sw.solver.newton(&sw.cs, &mut x, &x0, 1f64.to_radians(), 8);
            o.iterations as f64
        });
        lines.push(Line {
            case: "position solve (Newton), paper four-bar".into(),
            time: t,
            per: "solve",
            throughput: 1.0 / t,
            unit: "solves/s",
        });
    }
    for (name, label) in [
        ("paper_fourbar.toml", "paper four-bar, 1 centre"),
        ("paper_sixbar.toml", "paper six-bar, 3 centres"),
    ] {
        let (m, pairs) = shipped.mechanism(name)?;
        let mut s = CentreSweep::new(&m, &pairs, &revolution());
        let t = time(seconds, || s.run()) / 360.0;
        lines.push(Line {
            case: format!("sweep of 360 inputs, {label}"),
            time: t,
            per: "input step",
            throughput: 1.0 / t,
            unit: "input steps/s",
        });
        // The whole analysis of the same inputs and centres (residuals, centres in their
        // frames, the rows assembled), on kept buffers.
        let mut request = centrode::analysis::AnalysisRequest {
            phi: revolution(),
            ..Default::default()
        };
        for &(b, r) in &pairs {
            request = request.with_centre(b, r);
        }
        let mut analyzer = centrode::analysis::Analyzer::new(&m);
        let mut out = centrode::analysis::Analysis::default();
        let t = time(seconds, || {
            analyzer.analyze_into(&request, &mut out);
            out.sweep.x[0]
        }) / 360.0;
        lines.push(Line {
            case: format!("analysis of 360 inputs (Analyzer), {label}"),
            time: t,
            per: "input step",
            throughput: 1.0 / t,
            unit: "input steps/s",
        });
    }
    let mut speedups = Vec::new();
    for name in ["knee_fourbar.toml", "knee_sixbar.toml"] {
        let sp = shipped.synthesis(name)?;
        let short = name.trim_end_matches(".toml");
        let z = sp.initial_design();
        let mut ev = Evaluator::new(&sp);
        let t = time(seconds, || ev.objective(&z));
        lines.push(Line {
            case: format!("objective, {short}"),
            time: t,
            per: "evaluation",
            throughput: 1.0 / t,
            unit: "evaluations/s",
        });
        let mut g = vec![0.0; sp.n()];
        let t = time(seconds, || ev.objective_and_gradient(&z, &mut g));
        lines.push(Line {
            case: format!("objective and gradient, {short}"),
            time: t,
            per: "evaluation",
            throughput: 1.0 / t,
            unit: "evaluations/s",
        });
        let cands = sp.perturbed_designs(1024, 0.02, 0x2545_f491_4f6c_dd1d);
        let times = alternating_batches(&sp, &cands, threads, seconds)?;
        for (th, t, when) in [
            (1, times.awake[0], ""),
            (threads, times.awake[1], ""),
            (threads, times.cold[1], ", first after idling"),
        ] {
            lines.push(Line {
                case: format!("batch of 1024 candidates, {short}, {th} thread(s){when}"),
                time: t / 1024.0,
                per: "candidate",
                throughput: 1024.0 / t,
                unit: "candidates/s",
            });
        }
        speedups.push(Speedup {
            problem: short.to_string(),
            awake: times.awake_speedup,
            cold: times.cold_speedup,
        });
    }
    Ok((lines, speedups))
}

/// The table, ready to paste into an issue.
pub fn table(lines: &[Line], threads: usize, speedups: &[Speedup], ceiling: [f64; 2]) -> String {
    let mut s = String::from("| case | time | throughput |\n|---|---|---|\n");
    for l in lines {
        let t = if l.time < 1e-6 {
            format!("{:.0} ns per {}", l.time * 1e9, l.per)
        } else if l.time < 1e-3 {
            format!("{:.2} us per {}", l.time * 1e6, l.per)
        } else {
            format!("{:.2} ms per {}", l.time * 1e3, l.per)
        };
        s.push_str(&format!(
            "| {} | {} | {:.3e} {} |\n",
            l.case, t, l.throughput, l.unit
        ));
    }
    let each = |f: fn(&Speedup) -> f64| -> String {
        let v: Vec<String> = speedups
            .iter()
            .map(|x| format!("{} {:.2}x", x.problem, f(x)))
            .collect();
        v.join(", ")
    };
    s.push_str(&format!(
        "\nspeed-up of {threads} threads over 1 on candidate batches run back to back (median over alternating rounds): {}\n",
        each(|x| x.awake)
    ));
    s.push_str(&format!(
        "on the first batch after the threads sat idle: {}\n",
        each(|x| x.cold)
    ));
    s.push_str(&format!(
        "the machine's own ceiling for {threads} threads (register-only arithmetic alone and on {threads} threads at once): latency-bound {:.2}x, throughput-bound {:.2}x\n",
        ceiling[0], ceiling[1]
    ));
    s
}

/// `centrode bench`.
pub fn command(dir: &Path, threads: usize, seconds: f64) -> Result<()> {
    if threads == 0 {
        anyhow::bail!("--threads must be at least 1");
    }
    if !(seconds > 0.0 && seconds.is_finite()) {
        anyhow::bail!("--seconds must be positive, got {seconds}");
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let ticks = cpu_ticks();
    let (lines, speedups) = run(dir, threads, seconds)?;
    let ceiling = machine_ceiling(threads, seconds)?;
    let stolen = steal_share(ticks, cpu_ticks());
    say!(
        "centrode {} bench on {cores} core(s), {seconds} s per case",
        env!("CARGO_PKG_VERSION")
    );
    say!("{}", table(&lines, threads, &speedups, ceiling));
    if let Some(share) = stolen {
        say!(
            "CPU time taken by the hypervisor for others during the run (steal time): {:.1} %",
            100.0 * share
        );
    }
    Ok(())
}
