//! The commands of the `centrode` program, one module each, and what they share: printing
//! that survives a closed pipe, the interrupt flag set by Ctrl-C, and progress bars.

/// println! that ends the program quietly when stdout is closed (`centrode check f | head`).
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        if writeln!(std::io::stdout(), $($t)*).is_err() {
            std::process::exit(0)
        }
    }};
}

pub mod analyze;
pub mod bench;
pub mod check;
pub mod compare;
pub mod synth;

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};

use centrode::optim::Method;

/// The flag Ctrl-C sets, installed once for the whole program (the library only reads it).
pub fn interrupt_flag() -> Arc<AtomicBool> {
    static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();
    FLAG.get_or_init(|| {
        let flag = Arc::new(AtomicBool::new(false));
        let f = flag.clone();
        // Where no handler can be installed, Ctrl-C ends the program at once.
        let _ = ctrlc::set_handler(move || f.store(true, Ordering::Relaxed));
        flag
    })
    .clone()
}

/// Whether `text`, a problem file written as `path` (best.toml), loads as `centrode check`
/// would load it: its mechanism, analysis and synthesis sections. The optimizers can propose
/// a degenerate design (two points of a body driven together); such a file is not written.
pub fn loadable(path: &Path, text: &str) -> Result<(), String> {
    let p = centrode::Problem::parse(path, text).map_err(|e| e.to_string())?;
    let m = p.mechanism().map_err(|e| e.to_string())?;
    p.analysis_request(&m).map_err(|e| e.to_string())?;
    if p.file.synthesis.is_some() {
        p.synthesis().map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// The PNG of an SVG plot (`--png`), twice its size; warns when no font was found for the
/// text.
pub fn png_of(name: &str, svg: &str) -> anyhow::Result<(String, Vec<u8>)> {
    let png = centrode::report::png::render(svg, 2.0)
        .map_err(|e| anyhow::anyhow!("rendering {name}: {e}"))?;
    if !png.fonts {
        eprintln!("warning: no system font found: {name} is drawn without its text");
    }
    Ok((name.replace(".svg", ".png"), png.bytes))
}

/// Parses an optimizer name, with the list of names in the error.
pub fn parse_method(option: &str, name: &str) -> anyhow::Result<Method> {
    Method::parse(name.trim()).ok_or_else(|| {
        anyhow::anyhow!(
            "{option}: unknown optimizer \"{name}\" (choose one of {})",
            Method::names()
        )
    })
}

/// A title, or the file's path where the problem has none.
pub fn title_or(title: &str, file: &std::path::Path) -> String {
    if title.is_empty() {
        file.display().to_string()
    } else {
        title.to_string()
    }
}

/// Degrees for display: rounded to 1e-9 deg, so that 118 does not print as
/// 118.00000000000001.
pub fn degrees(d: f64) -> f64 {
    centrode::analysis::as_given(d)
}
