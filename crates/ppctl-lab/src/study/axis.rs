//! One axis of a study: a list of values (a grid) or a distribution to draw from.
//!
//! | form | values |
//! |---|---|
//! | `{ grid = [a, b, …] }` | the values given (numbers, strings, booleans, or arrays for an array key) |
//! | `{ linspace = [a, b, n] }` | $n$ values evenly spaced from $a$ to $b$ |
//! | `{ logspace = [a, b, n] }` | $n$ values from $a$ to $b$ evenly spaced in $\ln$ ($a, b > 0$) |
//! | `{ uniform = [a, b] }` | $U(a, b)$ |
//! | `{ log_uniform = [a, b] }` | $e^{U(\ln a, \ln b)}$, $0 < a < b$ |
//! | `{ normal = [\mu, \sigma] }` | $\mathcal N(\mu, \sigma^2)$; with `min` and/or `max` truncated to them |
//!
//! Every distribution is drawn as $F^{-1}(u)$ from one uniform $u \in (0, 1)$, so that random
//! and Latin-hypercube designs share one mechanism ([`Distribution::quantile`]).

use crate::scenario::Problem;

/// What an axis of `[study.vary]` says, before it is checked.
#[derive(Debug, Clone, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct AxisSpec {
    /// The values of a grid axis.
    pub grid: Option<Vec<toml::Value>>,
    /// `[a, b, n]`: $n$ evenly spaced values.
    pub linspace: Option<(f64, f64, usize)>,
    /// `[a, b, n]`: $n$ values evenly spaced in $\ln$.
    pub logspace: Option<(f64, f64, usize)>,
    /// `[a, b]`.
    pub uniform: Option<(f64, f64)>,
    /// `[a, b]`, $0 < a < b$.
    pub log_uniform: Option<(f64, f64)>,
    /// `[mean, std]`.
    pub normal: Option<(f64, f64)>,
    /// Lower truncation of `normal`.
    pub min: Option<f64>,
    /// Upper truncation of `normal`.
    pub max: Option<f64>,
}

/// A checked axis.
#[derive(Debug, Clone, PartialEq)]
pub enum Axis {
    /// A fixed list of values; grid axes form a Cartesian product.
    Grid(Vec<toml::Value>),
    /// A distribution, drawn once per sample.
    Random(Distribution),
}

/// A distribution of a random axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Distribution {
    /// $U(a, b)$.
    Uniform(f64, f64),
    /// $e^{U(\ln a, \ln b)}$.
    LogUniform(f64, f64),
    /// $\mathcal N(\mu, \sigma^2)$ truncated to $[lo, hi]$ (infinite when not truncated).
    Normal {
        /// $\mu$.
        mean: f64,
        /// $\sigma \ge 0$.
        std: f64,
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
}

impl Distribution {
    /// $F^{-1}(u)$ for $u \in (0, 1)$.
    pub fn quantile(&self, u: f64) -> f64 {
        match *self {
            Distribution::Uniform(a, b) => a + u * (b - a),
            Distribution::LogUniform(a, b) => (a.ln() + u * (b.ln() - a.ln())).exp(),
            Distribution::Normal { mean, std, lo, hi } => {
                if std == 0.0 {
                    return mean.clamp(lo, hi);
                }
                let (p_lo, p_hi) = (normal_cdf((lo - mean) / std), normal_cdf((hi - mean) / std));
                let z = normal_quantile(p_lo + u * (p_hi - p_lo));
                (mean + std * z).clamp(lo, hi)
            }
        }
    }
}

impl Axis {
    /// Checks `spec`, the axis of `key`: exactly one form, finite numbers, sensible ranges.
    pub fn from_spec(key: &str, spec: &AxisSpec) -> Result<Self, Problem> {
        let problem = |value: String, message: &str| Problem {
            key: format!("study.vary.\"{key}\""),
            value,
            message: message.to_string(),
        };
        let forms = [
            spec.grid.is_some(),
            spec.linspace.is_some(),
            spec.logspace.is_some(),
            spec.uniform.is_some(),
            spec.log_uniform.is_some(),
            spec.normal.is_some(),
        ];
        let allowed = "give exactly one of grid, linspace, logspace, uniform, log_uniform, normal";
        if forms.iter().filter(|&&f| f).count() != 1 {
            return Err(problem(format!("{spec:?}"), allowed));
        }
        if (spec.min.is_some() || spec.max.is_some()) && spec.normal.is_none() {
            return Err(problem(
                format!("min = {:?}, max = {:?}", spec.min, spec.max),
                "min and max truncate a normal axis only",
            ));
        }
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        if let Some(values) = &spec.grid {
            if values.is_empty() {
                return Err(problem("[]".into(), "a grid needs at least one value"));
            }
            if let Some(v) = values
                .iter()
                .find(|v| matches!(v, toml::Value::Float(f) if !f.is_finite()))
            {
                return Err(problem(v.to_string(), "grid values must be finite"));
            }
            if let Some(v) = values.iter().find(|v| matches!(v, toml::Value::Table(_))) {
                return Err(problem(
                    v.to_string(),
                    "grid values are numbers, strings, booleans or arrays; a table is set key by key",
                ));
            }
            return Ok(Axis::Grid(values.clone()));
        }
        if let Some((a, b, n)) = spec.linspace {
            if !finite(&[a, b]) || n == 0 {
                return Err(problem(
                    format!("[{a}, {b}, {n}]"),
                    "linspace = [a, b, n] needs finite a, b and n >= 1",
                ));
            }
            return Ok(Axis::Grid(spaced(a, b, n, |x| x, |x| x)));
        }
        if let Some((a, b, n)) = spec.logspace {
            if !(finite(&[a, b]) && a > 0.0 && b > 0.0) || n == 0 {
                return Err(problem(
                    format!("[{a}, {b}, {n}]"),
                    "logspace = [a, b, n] needs finite a, b > 0 and n >= 1",
                ));
            }
            return Ok(Axis::Grid(spaced(a, b, n, f64::ln, f64::exp)));
        }
        if let Some((a, b)) = spec.uniform {
            if !(finite(&[a, b]) && a < b) {
                return Err(problem(
                    format!("[{a}, {b}]"),
                    "uniform = [a, b] needs finite a < b",
                ));
            }
            return Ok(Axis::Random(Distribution::Uniform(a, b)));
        }
        if let Some((a, b)) = spec.log_uniform {
            if !(finite(&[a, b]) && 0.0 < a && a < b) {
                return Err(problem(
                    format!("[{a}, {b}]"),
                    "log_uniform = [a, b] needs finite 0 < a < b",
                ));
            }
            return Ok(Axis::Random(Distribution::LogUniform(a, b)));
        }
        let (mean, std) = spec.normal.expect("one form is set");
        if !(finite(&[mean, std]) && std >= 0.0) {
            return Err(problem(
                format!("[{mean}, {std}]"),
                "normal = [mean, std] needs a finite mean and a finite std >= 0",
            ));
        }
        let (lo, hi) = (
            spec.min.unwrap_or(f64::NEG_INFINITY),
            spec.max.unwrap_or(f64::INFINITY),
        );
        if lo.is_nan()
            || hi.is_nan()
            || !(lo < hi)
            || !(mean + 8.0 * std >= lo && mean - 8.0 * std <= hi)
        {
            return Err(problem(
                format!("min = {lo}, max = {hi}"),
                "a truncated normal needs min < max, within 8 std of the mean",
            ));
        }
        Ok(Axis::Random(Distribution::Normal { mean, std, lo, hi }))
    }
}

/// `n` values from `a` to `b`, evenly spaced after `to` (and mapped back by `from`); the ends
/// exact.
fn spaced(a: f64, b: f64, n: usize, to: fn(f64) -> f64, from: fn(f64) -> f64) -> Vec<toml::Value> {
    (0..n)
        .map(|k| {
            let v = match k {
                0 => a,
                _ if k == n - 1 => b,
                _ => from(to(a) + (to(b) - to(a)) * k as f64 / (n - 1) as f64),
            };
            toml::Value::Float(v)
        })
        .collect()
}

/// $\Phi(z)$, the standard normal distribution function.
pub fn normal_cdf(z: f64) -> f64 {
    0.5 * libm::erfc(-z / core::f64::consts::SQRT_2)
}

/// $\Phi^{-1}(p)$ for $p \in (0, 1)$: Acklam's rational approximation (relative error below
/// $1.2 \cdot 10^{-9}$) refined by one Halley step on $\Phi$, so about $10^{-15}$.
pub fn normal_quantile(p: f64) -> f64 {
    if p <= 0.0 {
        return f64::NEG_INFINITY;
    }
    if p >= 1.0 {
        return f64::INFINITY;
    }
    const A: [f64; 6] = [
        -3.969683028665376e1,
        2.209460984245205e2,
        -2.759285104469687e2,
        1.38357751867269e2,
        -3.066479806614716e1,
        2.506628277459239,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e1,
        1.615858368580409e2,
        -1.556989798598866e2,
        6.680131188771972e1,
        -1.328068155288572e1,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-3,
        -3.223964580411365e-1,
        -2.400758277161838,
        -2.549732539343734,
        4.374664141464968,
        2.938163982698783,
    ];
    const D: [f64; 4] = [
        7.784695709041462e-3,
        3.224671290700398e-1,
        2.445134137142996,
        3.754408661907416,
    ];
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    let x = if p < 0.02425 {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - 0.02425 {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    };
    // Halley: e = Φ(x) - p, u = e √(2π) e^{x²/2}, x ← x - u / (1 + x u / 2).
    let e = normal_cdf(x) - p;
    let u = e * (2.0 * core::f64::consts::PI).sqrt() * (0.5 * x * x).exp();
    x - u / (1.0 + 0.5 * x * u)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(toml_text: &str) -> AxisSpec {
        toml::from_str(toml_text).unwrap()
    }

    #[test]
    fn normal_quantile_inverts_the_cdf() {
        // Known quantiles.
        for (p, z) in [
            (0.5, 0.0),
            (0.975, 1.959963984540054),
            (0.841344746068543, 1.0),
            (1e-10, -6.361340902404056),
        ] {
            assert!(
                (normal_quantile(p) - z).abs() < 1e-9 * (1.0 + z.abs()),
                "p = {p}"
            );
        }
        for k in 1..1000 {
            let p = k as f64 / 1000.0;
            assert!(
                (normal_cdf(normal_quantile(p)) - p).abs() < 1e-14,
                "p = {p}"
            );
        }
    }

    #[test]
    fn grids_and_spacings() {
        let a = Axis::from_spec("k", &spec("linspace = [1.0, 2.0, 3]")).unwrap();
        assert_eq!(a, Axis::Grid(vec![1.0.into(), 1.5.into(), 2.0.into()]));
        let Axis::Grid(v) = Axis::from_spec("k", &spec("logspace = [1e-3, 1e1, 5]")).unwrap()
        else {
            panic!()
        };
        let v: Vec<f64> = v.iter().map(|x| x.as_float().unwrap()).collect();
        assert_eq!((v[0], v[4]), (1e-3, 1e1));
        assert!((v[2] - 0.1).abs() < 1e-15);
        let g = Axis::from_spec("c", &spec("grid = [\"proposed\", \"qiu\"]")).unwrap();
        assert_eq!(g, Axis::Grid(vec!["proposed".into(), "qiu".into()]));
    }

    #[test]
    fn distributions_map_u_to_their_range() {
        let u = Distribution::Uniform(8.0, 12.0);
        assert_eq!((u.quantile(0.0), u.quantile(0.5)), (8.0, 10.0));
        let l = Distribution::LogUniform(1e-3, 1e-1);
        assert!((l.quantile(0.5) - 1e-2).abs() < 1e-15);
        let Axis::Random(n) =
            Axis::from_spec("a", &spec("normal = [3.0, 0.3]\nmin = 2.9")).unwrap()
        else {
            panic!()
        };
        for k in 0..=100 {
            assert!(n.quantile(k as f64 / 100.0) >= 2.9);
        }
        // The truncation keeps the shape: the median of N(3, 0.3) cut below at 2.9.
        let m = n.quantile(0.5);
        assert!(m > 3.0 && m < 3.2, "{m}");
    }

    #[test]
    fn bad_axes_are_refused_by_key() {
        for (text, fragment) in [
            ("grid = []", "at least one value"),
            ("uniform = [2.0, 1.0]", "a < b"),
            ("normal = [0.0, -1.0]", "std >= 0"),
            ("log_uniform = [0.0, 1.0]", "0 < a < b"),
            ("logspace = [-1.0, 1.0, 3]", "a, b > 0"),
            ("linspace = [0.0, 1.0, 0]", "n >= 1"),
            ("uniform = [0.0, 1.0]\ngrid = [1]", "exactly one"),
            ("uniform = [0.0, 1.0]\nmin = 0.5", "normal axis only"),
            ("normal = [0.0, 1.0]\nmin = 2.0\nmax = 1.0", "min < max"),
            ("grid = [{ a = 1 }]", "key by key"),
        ] {
            let err = Axis::from_spec("plant.a", &spec(text)).unwrap_err();
            assert_eq!(err.key, "study.vary.\"plant.a\"");
            assert!(err.message.contains(fragment), "{text}: {}", err.message);
        }
    }
}
