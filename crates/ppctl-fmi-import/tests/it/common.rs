//! What the tests of the two test FMUs share: building a variant of either (`Spec`), opening
//! it, its value references, and the Duffing equations as the FMU is meant to compute them,
//! written here again so that the expected numbers do not come from the FMU.

use std::path::PathBuf;

use ppctl_fmi_import::{Experiment, Fmu, ModelExchange, OpenOptions};

pub use crate::make::Version;

// The value references, the same in both model descriptions.
pub const U: u32 = 0;
pub const D: u32 = 1;
pub const X1: u32 = 2;
pub const X2: u32 = 3;
pub const DELTA: u32 = 4;
pub const ALPHA: u32 = 5;
pub const BETA: u32 = 6;
pub const H: u32 = 7;
pub const FAULT: u32 = 10;
pub const T_KICK: u32 = 11;

/// The start values of delta, alpha, beta.
pub const DEFAULTS: [f64; 3] = [0.3, -1.0, 1.0];

/// How to build one test FMU.
pub struct Spec {
    /// Which of the two.
    pub version: Version,
    /// `-D` flags for the C compiler.
    pub defines: &'static [&'static str],
    /// Rewrites modelDescription.xml.
    pub edit: fn(&str) -> String,
    /// Where the binary goes in the archive; `None` leaves it out.
    pub binary: Option<&'static str>,
    /// Extra (empty) entries, e.g. another platform's binary.
    pub extra: &'static [&'static str],
}

impl Spec {
    /// The FMU of `version` as written: its binary where the standard puts it.
    pub const fn plain(version: Version) -> Spec {
        Spec {
            version,
            defines: &[],
            edit: |s| s.to_string(),
            binary: Some(version.binary()),
            extra: &[],
        }
    }
}

/// A built FMU; the folder holding it goes when this does.
pub struct TestFmu {
    _dir: tempfile::TempDir,
    pub path: PathBuf,
}

/// Builds `spec` into a fresh temporary folder; a warning of the C compiler fails it.
pub fn build(spec: &Spec) -> TestFmu {
    let dir = tempfile::tempdir().unwrap();
    // Named after the C source, as the model identifier is.
    let name = spec.version.source().trim_end_matches(".c");
    let so = dir.path().join(format!("{name}.so"));
    let flags: Vec<String> = ["-Wall", "-Wextra", "-Werror"]
        .iter()
        .map(|f| f.to_string())
        .chain(spec.defines.iter().map(|d| format!("-D{d}")))
        .collect();
    crate::make::compile(spec.version, &so, &flags);
    let xml = (spec.edit)(&crate::make::description(spec.version));
    let binary = spec.binary.map(|b| (b, Some(so.as_path())));
    let entries: Vec<_> = binary
        .into_iter()
        .chain(spec.extra.iter().map(|&e| (e, None)))
        .collect();
    let path = dir.path().join(format!("{name}.fmu"));
    crate::make::zip(&path, &xml, &entries);
    TestFmu { _dir: dir, path }
}

/// Builds `spec` and opens it.
pub fn open(spec: &Spec) -> (TestFmu, Fmu) {
    let built = build(spec);
    let fmu = Fmu::open_with(&built.path, &OpenOptions::new()).unwrap_or_else(|e| panic!("{e}"));
    (built, fmu)
}

pub fn at0() -> Experiment {
    Experiment::starting_at(0.0)
}

/// The Duffing right-hand side, as the FMU is meant to compute it: x1' = x2,
/// x2' = -delta x2 - alpha x1 - beta x1^3 + u.
pub fn f(p: [f64; 3], x: [f64; 2], u: f64) -> [f64; 2] {
    let [delta, alpha, beta] = p;
    [
        x[1],
        -delta * x[1] - alpha * x[0] - beta * x[0] * x[0] * x[0] + u,
    ]
}

/// The derivatives the model-exchange instance `me` gives at `(t, x)`.
pub fn derivatives(me: &mut ModelExchange, t: f64, x: [f64; 2]) -> [f64; 2] {
    me.set_time(t).unwrap();
    me.set_continuous_states(&x).unwrap();
    let mut dx = [0.0; 2];
    me.get_derivatives(&mut dx).unwrap();
    dx
}

/// One classical RK4 step of length `h` from `(t, x)` of x' = `rhs(t, x)`.
pub fn rk4(
    mut rhs: impl FnMut(f64, [f64; 2]) -> [f64; 2],
    t: f64,
    x: [f64; 2],
    h: f64,
) -> [f64; 2] {
    let add = |a: [f64; 2], k: [f64; 2], s: f64| [a[0] + s * k[0], a[1] + s * k[1]];
    let k1 = rhs(t, x);
    let k2 = rhs(t + h / 2.0, add(x, k1, h / 2.0));
    let k3 = rhs(t + h / 2.0, add(x, k2, h / 2.0));
    let k4 = rhs(t + h, add(x, k3, h));
    [0, 1].map(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

/// One communication step as the FMU's co-simulation is meant to take it: n = max(1,
/// round(H/h)) classical RK4 steps of H/n, u held.
pub fn rk4_step(p: [f64; 3], x: [f64; 2], u: f64, step: f64, h: f64) -> [f64; 2] {
    let n = (step / h).round().max(1.0);
    let mut x = x;
    for _ in 0..n as usize {
        x = rk4(|_, x| f(p, x, u), 0.0, x, step / n);
    }
    x
}

/// Whether `a` is `b` to the relative (above 1) or absolute (below) tolerance `tol`.
pub fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}
