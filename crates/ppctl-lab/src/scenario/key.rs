//! The declaration of a scenario key — its name, type, default or the rule that derives it,
//! allowed range and meaning — and the one routine that reads a table of keys by their
//! declarations: defaults filled, types and ranges checked, unknown keys refused.
//!
//! Every section of a scenario and every controller kind declares its keys as a `&[Key]`;
//! validation, `ppctl check`, `ppctl keys`, the did-you-mean of an unknown key and the key
//! tables of `docs/scenarios.md` all read those declarations, so a key is written once.

use super::error::Problem;
use super::nearest;
use toml::Value;

/// What a key holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Type {
    /// A real number (an integer is read as one).
    Number,
    /// A non-negative integer.
    Integer,
    /// `true` or `false`.
    Bool,
    /// Free text.
    Text,
    /// An expression (see `docs/scenarios.md`), parsed when the loop is built.
    Expression,
    /// One of these names.
    Choice(&'static [&'static str]),
    /// An array of numbers of this length.
    Numbers(Len),
    /// An array of numbers of this length, or the word `"initial"`: fitted to the initial state
    /// when the loop is built.
    NumbersOrInitial(Len),
    /// An array of names (non-empty strings, each once), between these lengths inclusive: a
    /// plant FMU's variables.
    Names(usize, usize),
    /// A table of names and finite numbers, each checked as the key `PATH.NAME`: a plant FMU's
    /// parameters, whose names its model description checks.
    NumberTable,
}

/// The length of an array key.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Len {
    /// $n$, one per state.
    Order,
    /// $n - 1$: one per command filter, inner stage or inner funnel.
    Inner,
    /// Between these, inclusive.
    Between(usize, usize),
    /// $n$, or none at all; one number stands for $n$ copies of it.
    OrderOrEmpty,
}

impl Len {
    /// Whether `len` is allowed for a plant of order `n`, and what is allowed.
    fn allows(self, len: usize, n: usize) -> (bool, String) {
        match self {
            Len::Order => (len == n, format!("{n} entries, one per state")),
            Len::Inner => (len + 1 == n, format!("{} entries", n - 1)),
            Len::Between(lo, hi) => ((lo..=hi).contains(&len), format!("{lo}..={hi} entries")),
            Len::OrderOrEmpty => (
                len == n || len == 0,
                format!("{n} entries (one per state), or none"),
            ),
        }
    }

    fn describe(self) -> String {
        match self {
            Len::Order => "n".into(),
            Len::Inner => "n − 1".into(),
            Len::Between(lo, hi) => format!("{lo}..={hi}"),
            Len::OrderOrEmpty => "n, one or no".into(),
        }
    }
}

/// The values a number (or each number of an array) may take.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Range {
    /// Anything of the key's type (text, expressions, booleans, choices).
    Any,
    /// A finite number.
    Finite,
    /// $> 0$, finite.
    Positive,
    /// $\ge 0$, finite.
    NonNegative,
    /// $> a$, finite.
    Above(f64),
    /// In the open interval $(a, b)$.
    Open(f64, f64),
    /// In the closed interval $[a, b]$.
    Closed(f64, f64),
    /// An integer in `lo..=hi`.
    Integers(u64, u64),
    /// Any number but NaN: $\pm\infty$ stands for no limit.
    Limit,
}

impl Range {
    /// Whether `v` is allowed.
    pub fn allows(self, v: f64) -> bool {
        match self {
            Range::Any => true,
            Range::Finite => v.is_finite(),
            Range::Positive => v.is_finite() && v > 0.0,
            Range::NonNegative => v.is_finite() && v >= 0.0,
            Range::Above(a) => v.is_finite() && v > a,
            Range::Open(a, b) => v > a && v < b,
            Range::Closed(a, b) => v >= a && v <= b,
            Range::Integers(lo, hi) => v >= lo as f64 && v <= hi as f64,
            Range::Limit => !v.is_nan(),
        }
    }

    /// The finite interval of the range, where it has one: a study's or a tuner's bounds.
    pub fn bounds(self) -> (Option<f64>, Option<f64>) {
        match self {
            Range::Any | Range::Finite => (None, None),
            Range::Positive | Range::NonNegative => (Some(0.0), None),
            Range::Above(a) => (Some(a), None),
            Range::Open(a, b) | Range::Closed(a, b) => (Some(a), Some(b)),
            Range::Integers(lo, hi) => (Some(lo as f64), Some(hi as f64)),
            Range::Limit => (None, None),
        }
    }

    /// What is allowed, as a message ends: "must be finite and > 0".
    pub fn requirement(self) -> String {
        match self {
            Range::Any => "may be anything".into(),
            Range::Finite => "must be finite".into(),
            Range::Positive => "must be finite and > 0".into(),
            Range::NonNegative => "must be finite and >= 0".into(),
            Range::Above(a) => format!("must be finite and > {a}"),
            Range::Open(a, b) => format!("must lie in the open interval ({a}, {b})"),
            Range::Closed(a, b) => format!("must lie in [{a}, {b}]"),
            Range::Integers(lo, hi) => format!("must be an integer in {lo}..={hi}"),
            Range::Limit => "must be a number (inf or -inf for no limit)".into(),
        }
    }

    /// The range as the key table writes it: `> 0`, `(0, 1)`.
    pub fn text(self) -> String {
        match self {
            Range::Any => String::new(),
            Range::Finite => "finite".into(),
            Range::Positive => "> 0".into(),
            Range::NonNegative => ">= 0".into(),
            Range::Above(a) => format!("> {a}"),
            Range::Open(a, b) => format!("({a}, {b})"),
            Range::Closed(a, b) => format!("[{a}, {b}]"),
            Range::Integers(lo, u64::MAX) => format!("integer >= {lo}"),
            Range::Integers(lo, hi) => format!("{lo}..={hi}"),
            Range::Limit => "a number or ±inf".into(),
        }
    }
}

/// A default written as a literal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Lit {
    /// A number.
    Num(f64),
    /// An integer.
    Int(i64),
    /// A boolean.
    Bool(bool),
    /// A string (a choice, an expression, text, or `"initial"`).
    Str(&'static str),
    /// These numbers.
    Nums(&'static [f64]),
    /// This number, once per entry of the key's [`Len`].
    Each(f64),
}

/// Where a key's value comes from when the file does not give it.
#[derive(Debug, Clone, Copy)]
pub enum Default {
    /// The file must give it.
    Required,
    /// Absent means absent (a scenario's name, its description).
    Absent,
    /// This value.
    Value(Lit),
    /// A rule over the keys read before it: `text` says it for the key table.
    Rule {
        /// The rule in words, for the key table.
        text: RuleText,
        /// The rule.
        rule: fn(&Context) -> Value,
    },
}

/// A rule in words: fixed, or written from the values the rule uses (the kinds' default
/// $t_s$, a law's constants), so that the key table cannot say another value than the rule
/// gives.
#[derive(Debug, Clone, Copy)]
pub enum RuleText {
    /// These words.
    Fixed(&'static str),
    /// The words this writes.
    Written(fn() -> String),
}

/// One key of a scenario.
#[derive(Debug, Clone, Copy)]
pub struct Key {
    /// Its name within its table; a dotted name is in a subtable (`observer.c1`).
    pub name: &'static str,
    /// What it holds.
    pub ty: Type,
    /// Its default, or the rule that derives it.
    pub default: Default,
    /// Its allowed values (each entry's, for an array).
    pub range: Range,
    /// What it means, with its unit (Markdown, math in `$…$`).
    pub meaning: &'static str,
    /// The paper's equations it enters, or the source it follows.
    pub equation: &'static str,
    /// Whether it is a key a user moves by hand to see what it does (a gain, a bandwidth, a
    /// bound of the funnel): `ppctl serve`'s page gives it a slider (one for each entry of an
    /// array).
    pub slider: bool,
}

impl Key {
    /// A key with no range to check and no equation; the builders below set the rest.
    pub const fn new(name: &'static str, ty: Type, meaning: &'static str) -> Self {
        Self {
            name,
            ty,
            default: Default::Required,
            range: Range::Any,
            meaning,
            equation: "",
            slider: false,
        }
    }

    /// A number.
    pub const fn number(
        name: &'static str,
        default: f64,
        range: Range,
        meaning: &'static str,
    ) -> Self {
        Self::new(name, Type::Number, meaning)
            .default(Lit::Num(default))
            .range(range)
    }

    /// An array of numbers, `each` once per entry.
    pub const fn numbers(
        name: &'static str,
        len: Len,
        each: f64,
        range: Range,
        meaning: &'static str,
    ) -> Self {
        Self::new(name, Type::Numbers(len), meaning)
            .default(Lit::Each(each))
            .range(range)
    }

    /// The default `lit`.
    pub const fn default(mut self, lit: Lit) -> Self {
        self.default = Default::Value(lit);
        self
    }

    /// The default derived by `rule`, said in words by `text`.
    pub const fn rule(mut self, text: &'static str, rule: fn(&Context) -> Value) -> Self {
        self.default = Default::Rule {
            text: RuleText::Fixed(text),
            rule,
        };
        self
    }

    /// The default derived by `rule`, said in the words `text` writes from the values the
    /// rule uses.
    pub const fn rule_written(mut self, text: fn() -> String, rule: fn(&Context) -> Value) -> Self {
        self.default = Default::Rule {
            text: RuleText::Written(text),
            rule,
        };
        self
    }

    /// No default: absent means absent.
    pub const fn absent(mut self) -> Self {
        self.default = Default::Absent;
        self
    }

    /// The allowed values.
    pub const fn range(mut self, range: Range) -> Self {
        self.range = range;
        self
    }

    /// The paper's equations (or the source) it enters.
    pub const fn eq(mut self, equation: &'static str) -> Self {
        self.equation = equation;
        self
    }

    /// A key to move by hand: the interactive page gives it a slider.
    pub const fn slider(mut self) -> Self {
        self.slider = true;
        self
    }

    /// The type as the key table writes it.
    pub fn type_text(&self) -> String {
        match self.ty {
            Type::Number => "number".into(),
            Type::Integer => "integer".into(),
            Type::Bool => "bool".into(),
            Type::Text => "text".into(),
            Type::Expression => "expression".into(),
            Type::Choice(names) => names
                .iter()
                .map(|n| format!("\"{n}\""))
                .collect::<Vec<_>>()
                .join(" | "),
            Type::Numbers(len) => format!("{} numbers", len.describe()),
            Type::NumbersOrInitial(len) => format!("{} numbers or \"initial\"", len.describe()),
            Type::Names(lo, hi) => format!("{lo}..={hi} names"),
            Type::NumberTable => "table of numbers".into(),
        }
    }

    /// The default as the key table writes it.
    pub fn default_text(&self) -> String {
        match self.default {
            Default::Required => "required".into(),
            Default::Absent => "none".into(),
            Default::Rule {
                text: RuleText::Fixed(text),
                ..
            } => text.into(),
            Default::Rule {
                text: RuleText::Written(text),
                ..
            } => text(),
            Default::Value(lit) => match lit {
                Lit::Num(v) => format!("`{}`", number_text(v)),
                Lit::Int(v) => format!("`{v}`"),
                Lit::Bool(v) => format!("`{v}`"),
                Lit::Str(s) => format!("`\"{s}\"`"),
                Lit::Nums(vs) => format!("`{}`", Value::Array(floats(vs))),
                Lit::Each(v) => format!("`{}` each", number_text(v)),
            },
        }
    }
}

/// A number as the key table writes it: TOML's form, in exponent form when very small or
/// large (`1e-8`, not `0.00000001`).
pub fn number_text(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-3..1e7).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        Value::Float(v).to_string()
    }
}

fn floats(vs: &[f64]) -> Vec<Value> {
    vs.iter().map(|&v| Value::Float(v)).collect()
}

/// What a rule may read: the plant's order and every key resolved before it.
#[derive(Debug, Clone)]
pub struct Context {
    /// The plant's order $n$.
    pub n: usize,
    /// The resolved tree so far.
    pub resolved: toml::Table,
}

impl Context {
    /// The resolved value at the dotted path `path`.
    pub fn get(&self, path: &str) -> Option<&Value> {
        at(&self.resolved, path)
    }

    /// The resolved number at `path` (NaN if there is none: a rule over a key that failed).
    pub fn num(&self, path: &str) -> f64 {
        self.get(path).and_then(as_number).unwrap_or(f64::NAN)
    }

    /// The resolved string at `path` (empty if there is none).
    pub fn text(&self, path: &str) -> &str {
        self.get(path).and_then(Value::as_str).unwrap_or("")
    }
}

/// The value at the dotted path `path` of `table` (`controller.observer.c1`).
pub fn at<'a>(table: &'a toml::Table, path: &str) -> Option<&'a Value> {
    let mut parts = path.split('.');
    let mut node = table.get(parts.next()?)?;
    for part in parts {
        node = node.get(part)?;
    }
    Some(node)
}

/// The dotted path of key `name` in the table at `section` (`""` for the top level).
pub fn join(section: &str, name: &str) -> String {
    if section.is_empty() {
        name.to_string()
    } else {
        format!("{section}.{name}")
    }
}

/// A TOML number as `f64` (an integer too).
pub fn as_number(v: &Value) -> Option<f64> {
    match v {
        Value::Float(x) => Some(*x),
        Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// Collects problems, each naming its key and value.
#[derive(Debug, Default)]
pub struct Checker {
    /// Every problem found so far.
    pub problems: Vec<Problem>,
}

impl Checker {
    /// Records a problem with `key`.
    pub fn fail(
        &mut self,
        key: impl Into<String>,
        value: impl ToString,
        message: impl Into<String>,
    ) {
        self.problems.push(Problem {
            key: key.into(),
            value: value.to_string(),
            message: message.into(),
        });
    }

    /// Records `message` against `key` unless `ok`.
    pub fn check(&mut self, ok: bool, key: &str, value: impl ToString, message: &str) {
        if !ok {
            self.fail(key, value, message);
        }
    }
}

/// The TOML text of a value, strings quoted.
pub fn repr(v: &Value) -> String {
    match v {
        Value::String(s) => format!("{s:?}"),
        other => other.to_string(),
    }
}

/// Takes the value at the dotted `name` out of `table` (removing an emptied subtable).
fn take(table: &mut toml::Table, name: &str) -> Option<Value> {
    match name.split_once('.') {
        None => table.remove(name),
        Some((head, rest)) => {
            let Some(Value::Table(sub)) = table.get_mut(head) else {
                return None;
            };
            let v = take(sub, rest);
            if sub.is_empty() {
                table.remove(head);
            }
            v
        }
    }
}

/// Puts `v` at the dotted `name` of `table`, creating subtables.
fn put(table: &mut toml::Table, name: &str, v: Value) {
    match name.split_once('.') {
        None => {
            table.insert(name.to_string(), v);
        }
        Some((head, rest)) => {
            let sub = table
                .entry(head.to_string())
                .or_insert_with(|| Value::Table(toml::Table::new()));
            if let Value::Table(sub) = sub {
                put(sub, rest, v);
            }
        }
    }
}

/// The dotted names of every leaf of `table` (a subtable's keys as `sub.key`).
fn leaves(table: &toml::Table, prefix: &str, out: &mut Vec<(String, Value)>) {
    for (k, v) in table {
        let name = format!("{prefix}{k}");
        match v {
            // An empty table sets nothing.
            Value::Table(sub) if sub.is_empty() => {}
            Value::Table(sub) => leaves(sub, &format!("{name}."), out),
            _ => out.push((name, v.clone())),
        }
    }
}

/// Reads the keys `keys` of the table at `section` (`"controller"`), taking them out of `input`
/// and putting each, checked or defaulted, into `ctx.resolved` under `section`. What is left in
/// `input` afterwards is for [`refuse_the_rest`].
pub fn read_keys(
    c: &mut Checker,
    section: &str,
    input: &mut toml::Table,
    keys: &[Key],
    ctx: &mut Context,
) {
    for key in keys {
        let path = join(section, key.name);
        let value = match take(input, key.name) {
            Some(v) => checked(c, &path, key, v, ctx.n),
            None => match key.default {
                Default::Required => {
                    // A misspelling of it among the keys given is the likely cause: say so
                    // first, as the error on the misspelt key would.
                    let mut given = Vec::new();
                    leaves(input, "", &mut given);
                    let given = given
                        .iter()
                        .map(|(g, _)| g.as_str())
                        .filter(|g| keys.iter().all(|k| k.name != *g));
                    let hint = nearest(key.name, given)
                        .map(|g| format!("is required; did you mean `{g}` as `{}`?", key.name))
                        .unwrap_or_else(|| "is required".into());
                    c.fail(&path, "(missing)", hint);
                    None
                }
                Default::Absent => None,
                Default::Value(lit) => Some(literal(lit, key.ty, ctx.n)),
                Default::Rule { rule, .. } => Some(rule(ctx)),
            },
        };
        if let Some(v) = value {
            put(&mut ctx.resolved, &path, v);
        }
    }
}

/// Refuses every key left in `input` after [`read_keys`]: a key of another kind of the same
/// table is "not used" with the keys this one reads; any other is unknown, with the nearest
/// key of `keys` suggested.
pub fn refuse_the_rest(
    c: &mut Checker,
    section: &str,
    input: &toml::Table,
    keys: &[&Key],
    others: &[(&str, &[Key])],
    what: &str,
) {
    let mut rest = Vec::new();
    leaves(input, "", &mut rest);
    let names: Vec<&str> = keys.iter().map(|k| k.name).collect();
    for (name, value) in rest {
        let path = join(section, &name);
        // A key's name may hold a dot (`observer.p1`); a leaf of a table-valued key
        // (`parameters.delta`) is judged by that key's name.
        let head = name.split('.').next().unwrap_or(&name);
        let owner: Vec<&str> = others
            .iter()
            .filter(|(_, ks)| ks.iter().any(|k| k.name == name || k.name == head))
            .map(|(kind, _)| *kind)
            .collect();
        let message = if let Some(first) = owner.first() {
            let whose = if owner.len() == 1 {
                format!("a key of \"{first}\"")
            } else {
                format!(
                    "a key of {}",
                    owner
                        .iter()
                        .map(|o| format!("\"{o}\""))
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            };
            format!(
                "is not used {what} ({whose}); remove it (it reads {})",
                names.join(", ")
            )
        } else {
            let hint = nearest(&name, names.iter().copied())
                .or_else(|| nearest(head, names.iter().copied()))
                .map(|n| format!("; did you mean `{n}`?"))
                .unwrap_or_default();
            format!(
                "unknown key `{name}` {what}{hint} (allowed: {})",
                names.join(", ")
            )
        };
        c.fail(path, repr(&value), message);
    }
}

/// The value of a literal default for a plant of order `n`.
fn literal(lit: Lit, ty: Type, n: usize) -> Value {
    match lit {
        Lit::Num(v) => Value::Float(v),
        Lit::Int(v) => Value::Integer(v),
        Lit::Bool(v) => Value::Boolean(v),
        Lit::Str(s) => Value::String(s.into()),
        Lit::Nums(vs) => Value::Array(floats(vs)),
        Lit::Each(v) => {
            let len = match ty {
                Type::Numbers(Len::Inner) | Type::NumbersOrInitial(Len::Inner) => n - 1,
                _ => n,
            };
            Value::Array(vec![Value::Float(v); len])
        }
    }
}

/// `v` checked against `key`'s type and range: the value to keep (numbers as floats), or
/// `None` with the problems recorded.
fn checked(c: &mut Checker, path: &str, key: &Key, v: Value, n: usize) -> Option<Value> {
    let problems = c.problems.len();
    let out = match key.ty {
        Type::Number => match as_number(&v) {
            Some(x) => {
                c.check(
                    key.range.allows(x),
                    path,
                    repr(&v),
                    &key.range.requirement(),
                );
                Some(Value::Float(x))
            }
            None => {
                c.fail(path, repr(&v), "expected a number");
                None
            }
        },
        Type::Integer => match v.as_integer() {
            Some(i) if i >= 0 => {
                c.check(
                    key.range.allows(i as f64),
                    path,
                    i,
                    &key.range.requirement(),
                );
                Some(v)
            }
            _ => {
                c.fail(path, repr(&v), "expected a non-negative integer");
                None
            }
        },
        Type::Bool => {
            c.check(v.is_bool(), path, repr(&v), "expected true or false");
            Some(v)
        }
        Type::Text | Type::Expression => {
            c.check(v.is_str(), path, repr(&v), "expected a string");
            Some(v)
        }
        Type::Choice(names) => choice(c, path, v, names),
        Type::NumbersOrInitial(_) if v.as_str() == Some("initial") => Some(v),
        // One number for every state.
        Type::Numbers(Len::OrderOrEmpty) if as_number(&v).is_some() => numbers(
            c,
            path,
            key,
            &Value::Array(vec![v; n]),
            Len::OrderOrEmpty,
            n,
        ),
        Type::Numbers(len) | Type::NumbersOrInitial(len) => numbers(c, path, key, &v, len, n),
        Type::Names(lo, hi) => names(c, path, v, lo, hi),
        Type::NumberTable => number_table(c, path, v),
    };
    (c.problems.len() == problems).then_some(out).flatten()
}

/// `v` if it is one of `names`.
fn choice(c: &mut Checker, path: &str, v: Value, names: &[&str]) -> Option<Value> {
    match v.as_str() {
        Some(s) if names.contains(&s) => Some(v),
        Some(s) => {
            let hint = nearest(s, names.iter().copied())
                .map(|n| format!("; did you mean `{n}`?"))
                .unwrap_or_default();
            c.fail(
                path,
                repr(&v),
                format!("unknown value `{s}`{hint} (allowed: {})", names.join(", ")),
            );
            None
        }
        None => {
            c.fail(
                path,
                repr(&v),
                format!("expected one of {}", names.join(", ")),
            );
            None
        }
    }
}

/// `v` as a table of floats, if each of its entries is a finite number.
fn number_table(c: &mut Checker, path: &str, v: Value) -> Option<Value> {
    let Value::Table(table) = v else {
        c.fail(
            path,
            repr(&v),
            "expected a table of names and their numbers",
        );
        return None;
    };
    let mut out = toml::Table::new();
    for (name, v) in table {
        match as_number(&v) {
            Some(x) if x.is_finite() => {
                out.insert(name, Value::Float(x));
            }
            _ => c.fail(join(path, &name), repr(&v), "expected a finite number"),
        }
    }
    Some(Value::Table(out))
}

/// `v` if it is an array of `lo..=hi` distinct non-empty strings.
fn names(c: &mut Checker, path: &str, v: Value, lo: usize, hi: usize) -> Option<Value> {
    let expected = format!("expected an array of {lo}..={hi} distinct names (strings)");
    let Some(items) = v.as_array() else {
        c.fail(path, repr(&v), expected);
        return None;
    };
    let texts: Vec<&str> = items.iter().filter_map(Value::as_str).collect();
    let distinct = texts
        .iter()
        .enumerate()
        .all(|(i, a)| !a.is_empty() && !texts[..i].contains(a));
    let ok = texts.len() == items.len() && (lo..=hi).contains(&items.len()) && distinct;
    c.check(ok, path, repr(&v), &expected);
    ok.then_some(v)
}

fn numbers(c: &mut Checker, path: &str, key: &Key, v: &Value, len: Len, n: usize) -> Option<Value> {
    let initial = matches!(key.ty, Type::NumbersOrInitial(_));
    let expected = if initial {
        "expected an array of numbers or \"initial\""
    } else {
        "expected an array of numbers"
    };
    let Some(items) = v.as_array() else {
        c.fail(path, repr(v), expected);
        return None;
    };
    let (ok, allowed) = len.allows(items.len(), n);
    if !ok {
        c.fail(
            path,
            repr(v),
            format!("needs {allowed}, has {}", items.len()),
        );
    }
    let mut out = Vec::with_capacity(items.len());
    for (i, item) in items.iter().enumerate() {
        match as_number(item) {
            Some(x) => {
                if !key.range.allows(x) {
                    c.fail(format!("{path}[{i}]"), repr(item), key.range.requirement());
                }
                out.push(Value::Float(x));
            }
            None => c.fail(format!("{path}[{i}]"), repr(item), "expected a number"),
        }
    }
    Some(Value::Array(out))
}

#[cfg(test)]
mod tests {
    use super::*;

    const KEYS: &[Key] = &[
        Key::number("a", 1.0, Range::Positive, "a"),
        Key::numbers("k", Len::Order, 5.0, Range::Positive, "gains"),
        Key::new("kind", Type::Choice(&["one", "two"]), "kind").default(Lit::Str("one")),
        Key::new("sub.b", Type::Number, "b").range(Range::Open(0.0, 1.0)),
    ];

    fn read(text: &str) -> (toml::Table, Vec<Problem>) {
        let mut input: toml::Table = toml::from_str(text).unwrap();
        let mut c = Checker::default();
        let mut ctx = Context {
            n: 2,
            resolved: toml::Table::new(),
        };
        read_keys(&mut c, "s", &mut input, KEYS, &mut ctx);
        let keys: Vec<&Key> = KEYS.iter().collect();
        refuse_the_rest(
            &mut c,
            "s",
            &input,
            &keys,
            &[("other", &[Key::number("z", 0.0, Range::Any, "z")])],
            "here",
        );
        (ctx.resolved, c.problems)
    }

    #[test]
    fn defaults_fill_and_integers_read_as_numbers() {
        let (r, p) = read("a = 2\nsub.b = 0.5");
        assert!(p.is_empty(), "{p:?}");
        let s = r["s"].as_table().unwrap();
        assert_eq!(s["a"], Value::Float(2.0));
        assert_eq!(s["k"], Value::Array(vec![Value::Float(5.0); 2]));
        assert_eq!(s["kind"].as_str(), Some("one"));
        assert_eq!(s["sub"]["b"], Value::Float(0.5));
    }

    #[test]
    fn a_required_key_missing_beside_a_misspelling_of_it_names_the_misspelling() {
        let (_, p) = read("sub = { bb = 0.5 }");
        let missing = p
            .iter()
            .find(|p| p.key == "s.sub.b")
            .expect("s.sub.b refused");
        assert_eq!(
            missing.message,
            "is required; did you mean `sub.bb` as `sub.b`?"
        );
    }

    #[test]
    fn every_problem_names_its_key() {
        let (_, p) = read("a = -1\nk = [1, 2, 3]\nkind = \"twoo\"\nz = 1\nkk = 2");
        let got: Vec<(&str, &str)> = p
            .iter()
            .map(|p| (p.key.as_str(), p.message.as_str()))
            .collect();
        assert_eq!(got[0], ("s.a", "must be finite and > 0"));
        assert_eq!(got[1], ("s.k", "needs 2 entries, one per state, has 3"));
        assert_eq!(
            got[2],
            (
                "s.kind",
                "unknown value `twoo`; did you mean `two`? (allowed: one, two)"
            )
        );
        assert_eq!(got[3].0, "s.sub.b");
        assert_eq!(got[3].1, "is required");
        assert!(
            got[4]
                .1
                .starts_with("unknown key `kk` here; did you mean `k`?"),
            "{}",
            got[4].1
        );
        assert!(
            got[5]
                .1
                .starts_with("is not used here (a key of \"other\")"),
            "{}",
            got[5].1
        );
    }
}
