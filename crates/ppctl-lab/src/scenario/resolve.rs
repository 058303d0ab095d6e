//! Resolution: a scenario's TOML tree read section by section by the key declarations
//! ([`sections`], [`controllers`]), every default filled,
//! every range and every rule across keys checked, into a typed [`Spec`].

use super::controllers::{self, kind_of, COMMON};
use super::error::Problem;
use super::key::{read_keys, refuse_the_rest, repr, Checker, Context, Key};
use super::sections::{self, of_kind, whole_multiple};
use super::spec::Spec;
use ppctl_sim::expr;
use serde::Deserialize;
use toml::Value;

/// The sections a scenario may have, in the order they are read.
const SECTIONS: &[&str] = &[
    "name",
    "description",
    "parameters",
    "simulation",
    "plant",
    "reference",
    "disturbance",
    "actuator",
    "controller",
    "sampled",
    "compare",
];

/// Fills every default and checks every key of `tree`; returns all problems found.
pub fn resolve(tree: &toml::Table) -> Result<Spec, Vec<Problem>> {
    let resolved = resolve_tree(tree)?;
    Spec::deserialize(Value::Table(resolved)).map_err(|e| {
        vec![Problem {
            key: "(scenario)".into(),
            value: String::new(),
            message: format!("the resolved scenario does not read back: {e}"),
        }]
    })
}

/// The resolved tree: `tree` with every default written in, numbers as floats.
pub fn resolve_tree(tree: &toml::Table) -> Result<toml::Table, Vec<Problem>> {
    let mut c = Checker::default();
    let mut input = tree.clone();
    let mut ctx = Context {
        n: 0,
        resolved: toml::Table::new(),
    };
    read_keys(&mut c, "", &mut input, sections::TOP, &mut ctx);
    for (key, value) in &input {
        if !SECTIONS.contains(&key.as_str()) {
            let hint = super::nearest(key, SECTIONS.iter().copied())
                .map(|n| format!("; did you mean `{n}`?"))
                .unwrap_or_default();
            c.fail(
                key,
                repr(value),
                format!(
                    "unknown key `{key}`{hint} (allowed: {})",
                    SECTIONS.join(", ")
                ),
            );
        }
    }
    let plant_table = section(&mut c, &input, "plant", true);
    let n = plant(&mut c, plant_table, &mut ctx);
    // [sampled] before [simulation]: the step and the record interval default to ones that fit
    // its period. Its noise has one entry per state, so it needs the order.
    let sampled_read = match (input.get("sampled"), n) {
        (Some(_), Some(_)) => {
            plain(&mut c, &input, "sampled", sections::SAMPLED, &mut ctx);
            true
        }
        _ => false,
    };
    plain(&mut c, &input, "simulation", sections::SIMULATION, &mut ctx);
    check_simulation(&mut c, &ctx);
    if sampled_read {
        check_sampling(&mut c, &ctx);
    }

    let parameters = section(&mut c, &input, "parameters", false);
    check_parameters(&mut c, &parameters, n);
    if !parameters.is_empty() {
        ctx.resolved
            .insert("parameters".into(), Value::Table(parameters));
    }
    plain(&mut c, &input, "reference", sections::REFERENCE, &mut ctx);
    plain(
        &mut c,
        &input,
        "disturbance",
        sections::DISTURBANCE,
        &mut ctx,
    );
    let actuator_table = section(&mut c, &input, "actuator", false);
    actuator(&mut c, actuator_table, &mut ctx);
    let controller = section(&mut c, &input, "controller", true);
    if n.is_some() {
        self::controller(&mut c, controller, &mut ctx);
    }
    match input.get("compare") {
        None => {}
        Some(Value::Table(t)) => {
            ctx.resolved
                .insert("compare".into(), Value::Table(t.clone()));
        }
        Some(other) => c.fail(
            "compare",
            repr(other),
            "must be a table: [compare] with controllers = [...] and [compare.NAME] tables",
        ),
    }
    if c.problems.is_empty() {
        Ok(ctx.resolved)
    } else {
        Err(c.problems)
    }
}

/// The table `name` of `input` (empty if absent; a problem if it is not a table, or is
/// `required` and absent).
fn section(c: &mut Checker, input: &toml::Table, name: &str, required: bool) -> toml::Table {
    match input.get(name) {
        None if required => {
            c.fail(name, "(missing)", format!("is required: a [{name}] table"));
            toml::Table::new()
        }
        None => toml::Table::new(),
        Some(Value::Table(t)) => t.clone(),
        Some(other) => {
            c.fail(name, repr(other), format!("must be a table: [{name}]"));
            toml::Table::new()
        }
    }
}

/// Reads `groups` of keys of the table at `path` from `input` and refuses what is left, with
/// `others` the keys of the table's other kinds and `what` the kind chosen (`for kind = "x"`).
fn read_section(
    c: &mut Checker,
    path: &str,
    mut input: toml::Table,
    groups: &[&[Key]],
    others: &[(&str, &[Key])],
    what: &str,
    ctx: &mut Context,
) {
    for keys in groups {
        read_keys(c, path, &mut input, keys, ctx);
    }
    let read: Vec<&Key> = groups.iter().flat_map(|g| g.iter()).collect();
    let what = if what.is_empty() {
        format!("in [{path}]")
    } else {
        what.to_string()
    };
    refuse_the_rest(c, path, &input, &read, others, &what);
}

/// A table of one kind only: its keys read from `input`'s table `name`, the rest refused.
fn plain(c: &mut Checker, input: &toml::Table, name: &str, keys: &[Key], ctx: &mut Context) {
    let table = section(c, input, name, false);
    read_section(c, name, table, &[keys], &[], "", ctx);
}

/// Refuses what is left of the table `path` of kind `kind` (one of `kinds`), which reads the
/// keys `read`: a key of another kind names it.
fn refuse_for_kind(
    c: &mut Checker,
    path: &str,
    input: &toml::Table,
    read: &[&Key],
    kinds: &[(&str, &[Key])],
    kind: &str,
) {
    let others: Vec<(&str, &[Key])> = kinds.iter().filter(|(k, _)| *k != kind).copied().collect();
    refuse_the_rest(
        c,
        path,
        input,
        read,
        &others,
        &format!("for kind = \"{kind}\""),
    );
}

/// `[plant]`; returns the order (and sets `ctx.n`), when it is known.
fn plant(c: &mut Checker, mut input: toml::Table, ctx: &mut Context) -> Option<usize> {
    let before = c.problems.len();
    read_keys(c, "plant", &mut input, &[sections::PLANT_KIND], ctx);
    if c.problems.len() > before {
        return None;
    }
    let kind = ctx.text("plant.kind").to_string();
    let own = of_kind(sections::PLANTS, &kind);
    read_keys(c, "plant", &mut input, own, ctx);
    let n = match kind.as_str() {
        "one-link" => Some(2),
        "third-order" => Some(3),
        "fmu" => ctx
            .get("plant.states")
            .and_then(Value::as_array)
            .map(Vec::len),
        _ => ctx
            .get("plant.order")
            .and_then(Value::as_integer)
            .map(|n| n as usize),
    };
    let n = n.filter(|_| c.problems.len() == before)?;
    ctx.n = n;
    let initial_state = if kind == "fmu" {
        &sections::FMU_INITIAL_STATE
    } else {
        &sections::INITIAL_STATE
    };
    read_keys(
        c,
        "plant",
        &mut input,
        std::slice::from_ref(initial_state),
        ctx,
    );
    let mut read: Vec<&Key> = vec![&sections::PLANT_KIND];
    read.extend(own.iter());
    read.push(initial_state);
    refuse_for_kind(c, "plant", &input, &read, sections::PLANTS, &kind);
    Some(n)
}

fn actuator(c: &mut Checker, mut input: toml::Table, ctx: &mut Context) {
    let before = c.problems.len();
    read_keys(c, "actuator", &mut input, &[sections::ACTUATOR_KIND], ctx);
    if c.problems.len() > before {
        return;
    }
    let kind = ctx.text("actuator.kind").to_string();
    let own = of_kind(sections::ACTUATORS, &kind);
    read_keys(c, "actuator", &mut input, own, ctx);
    let mut read: Vec<&Key> = vec![&sections::ACTUATOR_KIND];
    read.extend(own.iter());
    refuse_for_kind(c, "actuator", &input, &read, sections::ACTUATORS, &kind);
    if kind == "saturation" {
        let (lo, hi) = (ctx.num("actuator.min"), ctx.num("actuator.max"));
        if lo.is_finite() && hi.is_finite() && !(lo < hi) {
            c.fail(
                "actuator.min",
                Value::Float(lo),
                format!("must be < actuator.max = {}", Value::Float(hi)),
            );
        }
    }
}

fn controller(c: &mut Checker, mut input: toml::Table, ctx: &mut Context) {
    let before = c.problems.len();
    read_keys(c, "controller", &mut input, &[controllers::KIND_KEY], ctx);
    if c.problems.len() > before {
        return;
    }
    let law = kind_of(ctx);
    if !law.fits(ctx.n) {
        c.fail(
            "controller.kind",
            format!("{:?}", law.name),
            format!(
                "\"{}\" controls plants of {}; the plant has n = {}",
                law.name,
                law.orders_text(),
                ctx.n
            ),
        );
        return;
    }
    let funnel = match input.remove("funnel") {
        None => toml::Table::new(),
        Some(Value::Table(t)) => t,
        Some(other) => {
            c.fail(
                "controller.funnel",
                repr(&other),
                "must be a table: [controller.funnel]",
            );
            toml::Table::new()
        }
    };
    read_keys(c, "controller", &mut input, COMMON, ctx);
    for group in law.keys {
        read_keys(c, "controller", &mut input, group, ctx);
    }
    let mut read: Vec<&Key> = vec![&controllers::KIND_KEY];
    read.extend(COMMON.iter());
    read.extend(law.own_keys());
    let others: Vec<(&str, &[Key])> = controllers::KINDS
        .iter()
        .filter(|k| k.name != law.name)
        .flat_map(|k| k.keys.iter().map(move |g| (k.name, *g)))
        .collect();
    refuse_the_rest(
        c,
        "controller",
        &input,
        &read,
        &others,
        &format!("for kind = \"{}\"", law.name),
    );
    (law.check)(c, ctx);
    self::funnel(c, funnel, ctx);
}

fn funnel(c: &mut Checker, mut input: toml::Table, ctx: &mut Context) {
    let path = "controller.funnel";
    let before = c.problems.len();
    read_keys(
        c,
        path,
        &mut input,
        &[sections::FUNNEL_KIND, sections::FUNNEL_TRANSFORM],
        ctx,
    );
    if c.problems.len() > before {
        return;
    }
    let (kind, transform) = (
        ctx.text("controller.funnel.kind").to_string(),
        ctx.text("controller.funnel.transform").to_string(),
    );
    let bounds = of_kind(sections::FUNNEL_BOUNDS, &transform);
    let shape = of_kind(sections::FUNNEL_SHAPES, &kind);
    read_keys(c, path, &mut input, bounds, ctx);
    read_keys(c, path, &mut input, shape, ctx);
    let mut read: Vec<&Key> = vec![&sections::FUNNEL_KIND, &sections::FUNNEL_TRANSFORM];
    read.extend(bounds.iter().chain(shape.iter()));
    let others: Vec<(String, &[Key])> = sections::FUNNEL_BOUNDS
        .iter()
        .filter(|(t, _)| *t != transform)
        .map(|(t, keys)| (format!("transform = \"{t}\""), *keys))
        .chain(
            sections::FUNNEL_SHAPES
                .iter()
                .filter(|(k, _)| *k != kind)
                .map(|(k, keys)| (format!("kind = \"{k}\""), *keys)),
        )
        .collect();
    let others: Vec<(&str, &[Key])> = others.iter().map(|(n, k)| (n.as_str(), *k)).collect();
    let what = format!("with transform = \"{transform}\" and kind = \"{kind}\"");
    refuse_the_rest(c, path, &input, &read, &others, &what);
    if c.problems.len() > before {
        return;
    }
    if transform == "log" && kind == "fractional" {
        c.fail(
            "controller.funnel.kind",
            "\"fractional\"",
            "Qiu's fractional bound is symmetric: use transform = \"tan\", or kind = \"polynomial\" | \"exponential\"",
        );
    }
    if transform == "log" {
        let v = |k: &str| ctx.num(&format!("controller.funnel.{k}"));
        let (l0, la, k0, ka) = (v("lower0"), v("lower_inf"), v("upper0"), v("upper_inf"));
        let f = |x: f64| Value::Float(x).to_string();
        c.check(
            l0 < k0,
            "controller.funnel.lower0",
            f(l0),
            &format!("must be < controller.funnel.upper0 = {}", f(k0)),
        );
        c.check(
            la < ka,
            "controller.funnel.lower_inf",
            f(la),
            &format!("must be < controller.funnel.upper_inf = {}", f(ka)),
        );
        if ctx
            .get("controller.funnel.paper_ordering")
            .and_then(Value::as_bool)
            == Some(true)
        {
            let why = "(the paper's l_a < l_0, k_a < k_0: both bounds decrease; set controller.funnel.paper_ordering = false for a rising lower bound)";
            c.check(
                la < l0,
                "controller.funnel.lower_inf",
                f(la),
                &format!("must be < controller.funnel.lower0 = {} {why}", f(l0)),
            );
            c.check(
                ka < k0,
                "controller.funnel.upper_inf",
                f(ka),
                &format!("must be < controller.funnel.upper0 = {} {why}", f(k0)),
            );
        }
    }
}

fn check_simulation(c: &mut Checker, ctx: &Context) {
    let v = |k: &str| ctx.num(&format!("simulation.{k}"));
    let (duration, dt, record, h_min) = (v("duration"), v("dt"), v("record_interval"), v("h_min"));
    let ok = |x: f64| x.is_finite() && x > 0.0;
    let f = |x: f64| Value::Float(x).to_string();
    if ok(record) && ok(duration) && record > duration {
        c.fail(
            "simulation.record_interval",
            f(record),
            format!("must be at most simulation.duration = {}", f(duration)),
        );
    }
    // A sampled run steps within each period and records at sample instants: its own checks
    // (dt divides 1/rate, record_interval is a multiple of it) are in `check_sampling`, and
    // it ends at the last sample, so the duration need not be a whole number of steps.
    let sampled = ctx.num("sampled.rate").is_finite();
    match ctx.text("simulation.integrator") {
        "rk4" | "euler" if ok(dt) => {
            if !sampled && ok(record) && !whole_multiple(record, dt) {
                c.fail(
                    "simulation.record_interval",
                    f(record),
                    format!("must be a whole multiple of simulation.dt = {}", f(dt)),
                );
            }
            if !sampled && ok(duration) && !whole_multiple(duration, dt) {
                c.fail(
                    "simulation.duration",
                    f(duration),
                    format!("must be a whole multiple of simulation.dt = {}", f(dt)),
                );
            }
            if duration.is_finite() && duration / dt > 1e10 {
                c.fail(
                    "simulation.dt",
                    f(dt),
                    "gives more than 1e10 steps; choose a larger step",
                );
            }
        }
        "dopri5" if h_min.is_finite() && duration.is_finite() && h_min >= duration => {
            // A smallest step as long as the run stops it at t = 0: bad input, not a failure.
            c.fail(
                "simulation.h_min",
                f(h_min),
                format!("must be < simulation.duration = {}", f(duration)),
            );
        }
        _ => {}
    }
}

/// `[sampled]` against `[simulation]`: $T_s = 1/\text{rate}$ fits in the run, divides
/// `record_interval`, and holds a whole number of fixed steps.
fn check_sampling(c: &mut Checker, ctx: &Context) {
    let rate = ctx.num("sampled.rate");
    if !(rate.is_finite() && rate > 0.0) {
        return;
    }
    let f = |x: f64| Value::Float(x).to_string();
    let ts = 1.0 / rate;
    let duration = ctx.num("simulation.duration");
    let record = ctx.num("simulation.record_interval");
    let dt = ctx.num("simulation.dt");
    if duration.is_finite() && duration > 0.0 {
        let periods = (duration / ts + 1e-9).floor();
        if periods < 1.0 {
            c.fail("sampled.rate", f(rate), format!("gives a sampling interval 1/rate = {ts} s longer than simulation.duration = {}", f(duration)));
        } else if periods > 9.007_199_254_740_992e15 {
            c.fail(
                "sampled.rate",
                f(rate),
                "is too high: more than 2^53 samples",
            );
        }
    }
    if record.is_finite() && record > 0.0 && !whole_multiple(record, ts) {
        c.fail("sampled.rate", f(rate), format!("gives a sampling interval 1/rate = {ts} s that does not divide simulation.record_interval = {}", f(record)));
    }
    let fixed = matches!(ctx.text("simulation.integrator"), "rk4" | "euler");
    if fixed && dt.is_finite() && dt > 0.0 && !whole_multiple(ts, dt) {
        c.fail(
            "simulation.dt",
            f(dt),
            format!(
                "must divide the sampling interval 1/sampled.rate = {ts} s (sampled.rate = {})",
                f(rate)
            ),
        );
    }
}

/// `[parameters]`: each name must be free to stand for its number in every expression, so it
/// may not be a variable (`t`, `x1..xn`), a constant or a function of the expressions.
fn check_parameters(c: &mut Checker, params: &toml::Table, n: Option<usize>) {
    let vars: Vec<String> = n.map_or_else(
        || vec!["t".to_string()],
        ppctl_sim::plant::ExpressionPlant::variables,
    );
    for (name, v) in params {
        let key = format!("parameters.{name}");
        if !expr::is_name(name) {
            c.fail(&key, repr(v), format!("`{name}` is not a name an expression can use: ASCII letters, digits and `_`, not starting with a digit"));
        } else if vars.contains(name) {
            c.fail(
                &key,
                repr(v),
                format!(
                    "`{name}` is a variable of the expressions ({}); choose another name",
                    vars.join(", ")
                ),
            );
        } else if let Some(what) = expr::reserved(name) {
            c.fail(
                &key,
                repr(v),
                format!("`{name}` is the {what} `{name}` of the expressions; choose another name"),
            );
        }
        match super::key::as_number(v) {
            Some(x) if x.is_finite() => {}
            Some(_) => c.fail(&key, repr(v), "must be finite"),
            None => c.fail(&key, repr(v), "expected a number"),
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::scenario::{Problem, Scenario, ScenarioError};

    /// The problems of the paper's one-link case with these `[parameters]` lines.
    fn problems(parameters: &str) -> Vec<Problem> {
        let text = format!(
            "[parameters]\n{parameters}\n[plant]\nkind = \"one-link\"\n\
             initial_state = [5.0, 0.2]\n[controller]\nkind = \"proposed\"\n"
        );
        match Scenario::parse(&text, "test.toml", &[]) {
            Err(ScenarioError::Invalid { problems, .. }) => problems,
            other => panic!("{parameters}: {other:?}"),
        }
    }

    #[test]
    fn parameter_names_that_an_expression_cannot_use_are_refused() {
        let cases = [
            ("\"1a\" = 1.0", "parameters.1a", "is not a name"),
            ("\"a b\" = 1.0", "parameters.a b", "is not a name"),
            (
                "t = 1.0",
                "parameters.t",
                "a variable of the expressions (t, x1, x2)",
            ),
            (
                "x2 = 1.0",
                "parameters.x2",
                "a variable of the expressions (t, x1, x2)",
            ),
            ("pi = 3.0", "parameters.pi", "the constant `pi`"),
            ("e = 2.7", "parameters.e", "the constant `e`"),
            ("sin = 1.0", "parameters.sin", "the function `sin`"),
            ("log10 = 1.0", "parameters.log10", "the function `log10`"),
        ];
        for (line, key, needle) in cases {
            let p = problems(line);
            assert_eq!(p.len(), 1, "{line}: {p:?}");
            assert_eq!(p[0].key, key, "{line}");
            assert!(p[0].message.contains(needle), "{line}: {}", p[0].message);
            assert!(p[0].message.contains("choose another name") || needle == "is not a name");
        }
    }

    #[test]
    fn parameter_values_must_be_finite_numbers() {
        for (line, value) in [("a = nan", "nan"), ("a = inf", "inf"), ("a = -inf", "-inf")] {
            let p = problems(line);
            assert_eq!(
                (p[0].key.as_str(), p[0].value.as_str()),
                ("parameters.a", value)
            );
            assert_eq!(p[0].message, "must be finite");
        }
        let p = problems("a = \"ten\"");
        assert_eq!(p[0].key, "parameters.a");
        assert_eq!(p[0].value, "\"ten\"");
        assert_eq!(p[0].message, "expected a number");
        // Every problem at once, an integer is a number.
        let p = problems("a = 3\nt = nan\nsin = 1.0");
        let keys: Vec<&str> = p.iter().map(|p| p.key.as_str()).collect();
        assert_eq!(keys, ["parameters.sin", "parameters.t", "parameters.t"]);
    }

    #[test]
    fn state_names_follow_the_plant_order() {
        let text = "[parameters]\nx3 = 1.0\n[plant]\nkind = \"third-order\"\n\
                    initial_state = [5.0, 0.0, 0.0]\n[controller]\nkind = \"proposed\"\n";
        let err = Scenario::parse(text, "test.toml", &[]).unwrap_err();
        assert!(
            err.to_string()
                .contains("parameters.x3 = 1.0: `x3` is a variable"),
            "{err}"
        );
    }

    /// The problems of an FMU plant's `[plant]` with these extra lines (parsing reads no FMU).
    fn fmu_plant_problems(lines: &str) -> Vec<Problem> {
        let text = format!(
            "[plant]\nkind = \"fmu\"\npath = \"x.fmu\"\ninput = \"u\"\n\
             states = [\"x1\", \"x2\"]\n{lines}\n[controller]\nkind = \"proposed\"\n"
        );
        match Scenario::parse(&text, "test.toml", &[]) {
            Err(ScenarioError::Invalid { problems, .. }) => problems,
            other => panic!("{lines}: {other:?}"),
        }
    }

    #[test]
    fn an_fmu_plants_parameters_are_a_key_of_its_kind() {
        let p = fmu_plant_problems("[plant.paramters]\ndelta = 0.3");
        assert_eq!(p.len(), 1, "{p:?}");
        assert_eq!(p[0].key, "plant.paramters.delta");
        assert!(
            p[0].message.contains("did you mean `parameters`?")
                && p[0]
                    .message
                    .contains("interface, parameters, initial_state"),
            "{}",
            p[0].message
        );
        // Each entry is checked as its own key, every problem at once.
        let p = fmu_plant_problems("[plant.parameters]\ndelta = \"x\"\nalpha = nan\nbeta = 2");
        let found: Vec<(&str, &str)> = p
            .iter()
            .map(|p| (p.key.as_str(), p.message.as_str()))
            .collect();
        assert_eq!(
            found,
            [
                ("plant.parameters.alpha", "expected a finite number"),
                ("plant.parameters.delta", "expected a finite number"),
            ]
        );
        let p = fmu_plant_problems("parameters = 3");
        assert_eq!(
            (p[0].key.as_str(), p[0].message.as_str()),
            (
                "plant.parameters",
                "expected a table of names and their numbers"
            )
        );
        // Another plant kind does not read it.
        let text = "[plant]\nkind = \"one-link\"\ninitial_state = [5.0, 0.2]\n\
                    [plant.parameters]\ndelta = 0.3\n[controller]\nkind = \"proposed\"\n";
        let err = Scenario::parse(text, "test.toml", &[])
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("plant.parameters.delta = 0.3: is not used for kind = \"one-link\" (a key of \"fmu\")"),
            "{err}"
        );
    }
}
