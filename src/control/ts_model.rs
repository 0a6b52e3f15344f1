//! The TS model file of docs/ts-model.md, read and checked: the same keys, the same order of
//! checks and the same messages as `python/ts_model.py`'s `check` (a refusal names the key:
//! `rule[2].a: expected 4 numbers (order = 4), got 3`), so `scripts/ts-model check` and the
//! controller generator accept and refuse the same files (tests/ts_model_file.rs runs both).
//! The design checks that need the design itself (sampling, controllability) are in
//! [`super::ts_mrac`].

use std::fmt;

/// Largest plant order n.
pub const MAX_ORDER: usize = 8;
/// Largest number of rules.
pub const MAX_RULES: usize = 16;

const MEMBERSHIP_TYPES: [&str; 4] = ["triangular", "trapezoidal", "gaussian", "sector"];
const REFERENCE_PATTERNS: [&str; 3] = ["paper", "binomial", "butterworth"];
const PLANT_KEYS: [&str; 6] = [
    "name",
    "order",
    "premise",
    "premise_range",
    "rule",
    "source",
];
const DESIGN_KEYS: [&str; 5] = [
    "reference",
    "u_max",
    "period",
    "estimator_bandwidth",
    "adaptation",
];
/// Optional design keys.
const OPTIONAL_KEYS: [&str; 2] = ["estimator_input_gain", "measurements"];
/// Keys of the `[adaptation]` table.
const ADAPTATION_KEYS: [&str; 5] = [
    "gamma_bar",
    "sigma",
    "input_gain_range",
    "input_gain_band",
    "input_gain_memory",
];
/// Keys of the `[measurements]` table.
const MEASUREMENT_KEYS: [&str; 2] = ["y_noise", "derivatives"];
/// Keys of one measured derivative.
const DERIVATIVE_KEYS: [&str; 2] = ["order", "noise"];
const RULE_KEYS: [&str; 4] = ["a", "b", "point", "membership"];
/// Points of the coverage grid on the premise range (as the Python checker).
const COVERAGE_POINTS: usize = 4001;

/// A model file that breaks the format: `key` names the offending key (`rule[2].a`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ModelFileError {
    /// The key, as `check` names it (`rule[j].KEY`, j from 1; `(file)` for a TOML error).
    pub key: String,
    /// What is wrong with it.
    pub message: String,
}

impl ModelFileError {
    /// An error at `key`.
    pub fn new(key: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            key: key.into(),
            message: message.into(),
        }
    }
}

impl fmt::Display for ModelFileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.key, self.message)
    }
}

impl std::error::Error for ModelFileError {}

/// A rule's membership function μ_j of the premise value (docs/ts-model.md, Memberships).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Membership {
    /// `[left, peak, right]`; an infinite side is a shoulder.
    Triangular([f64; 3]),
    /// `[a, b, c, d]`; `a = b = -inf` or `c = d = inf` are shoulders.
    Trapezoidal([f64; 4]),
    /// `[centre, sigma]`.
    Gaussian([f64; 2]),
    /// The exact sector form of sin p on [−ω, ω]: `upper` (slope 1) or lower (slope sin ω/ω).
    Sector {
        /// ω, 0 < ω < π.
        omega: f64,
        /// The upper rule (else the lower).
        upper: bool,
    },
}

impl Membership {
    /// μ(x), as `python/ts_model.py::membership_value` computes it (the checker's definition).
    pub fn value(&self, x: f64) -> f64 {
        match *self {
            Membership::Triangular([l, p, r]) => trapezoid(l, p, p, r, x),
            Membership::Trapezoidal([a, b, c, d]) => trapezoid(a, b, c, d, x),
            Membership::Gaussian([c, s]) => {
                let t = (x - c) / s;
                (-0.5 * (t * t)).exp()
            }
            Membership::Sector { omega, upper } => {
                let alpha = omega.sin() / omega;
                let s = if x.abs() >= omega {
                    alpha
                } else if x == 0.0 {
                    1.0
                } else {
                    (x.sin() / x).clamp(alpha, 1.0)
                };
                let up = (s - alpha) / (1.0 - alpha);
                if upper {
                    up
                } else {
                    1.0 - up
                }
            }
        }
    }

    /// The finite points where the shape changes (the checker samples them).
    pub fn breakpoints(&self) -> Vec<f64> {
        match *self {
            Membership::Triangular(p) => p.into_iter().filter(|v| v.is_finite()).collect(),
            Membership::Trapezoidal(p) => p.into_iter().filter(|v| v.is_finite()).collect(),
            Membership::Gaussian([c, _]) => vec![c],
            Membership::Sector { omega, .. } => vec![-omega, 0.0, omega],
        }
    }

    /// The type name of the file.
    pub fn type_name(&self) -> &'static str {
        match self {
            Membership::Triangular(_) => "triangular",
            Membership::Trapezoidal(_) => "trapezoidal",
            Membership::Gaussian(_) => "gaussian",
            Membership::Sector { .. } => "sector",
        }
    }
}

fn trapezoid(rise: f64, top_lo: f64, top_hi: f64, fall: f64, x: f64) -> f64 {
    if x < top_lo {
        if rise == f64::NEG_INFINITY {
            return 1.0;
        }
        return if top_lo > rise {
            ((x - rise) / (top_lo - rise)).max(0.0)
        } else {
            0.0
        };
    }
    if x > top_hi {
        if fall == f64::INFINITY {
            return 1.0;
        }
        return if fall > top_hi {
            ((fall - x) / (fall - top_hi)).max(0.0)
        } else {
            0.0
        };
    }
    1.0
}

/// The pole pattern of the reference model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pattern {
    /// ω0·{−1, −2, −1 ± j} (order 4 only), the existing controller's.
    Paper,
    /// All poles at −ω0.
    Binomial,
    /// The Butterworth poles of cut-off ω0.
    Butterworth,
}

impl Pattern {
    /// The name in the file.
    pub fn name(self) -> &'static str {
        match self {
            Pattern::Paper => "paper",
            Pattern::Binomial => "binomial",
            Pattern::Butterworth => "butterworth",
        }
    }
}

/// One rule: zn' = a·z + b u near its point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rule {
    /// a_j (the first `order` entries; the rest 0).
    pub a: [f64; MAX_ORDER],
    /// b_j > 0.
    pub b: f64,
    /// The operating point (informational).
    pub point: Option<f64>,
    /// μ_j.
    pub membership: Membership,
}

/// A measured derivative of y (`[measurements] derivatives`): y^(order) = z[order + 1] is an
/// input of the generated controller, with the declared noise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeasuredDerivative {
    /// The derivative order k, 1 ≤ k ≤ n − 1.
    pub order: usize,
    /// Standard deviation of the measurement noise per sample (unit of y / s^k); 0: exact.
    pub noise: f64,
}

/// The identification of the input gain (`[adaptation] input_gain_range`, `input_gain_band`,
/// `input_gain_memory`): a common factor β on the rules' b, b_true = β b_j, estimated in a band.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InputGainId {
    /// The factors β may take, 0 < low ≤ 1 ≤ high.
    pub range: (f64, f64),
    /// The band [low, high] (rad/s) the estimate is taken in.
    pub band: (f64, f64),
    /// The memory (s): the time constant of the exponential forgetting.
    pub memory: f64,
}

/// A checked model file.
#[derive(Clone, Debug, PartialEq)]
pub struct TsModel {
    /// The model identifier.
    pub name: String,
    /// n.
    pub order: usize,
    /// The premise variable's name.
    pub premise: String,
    /// The interval the memberships cover (given, or from the first to the last breakpoint).
    pub premise_range: (f64, f64),
    /// The rules, in file order.
    pub rules: Vec<Rule>,
    /// ω0 (rad/s).
    pub omega0: f64,
    /// The reference pattern.
    pub pattern: Pattern,
    /// Input limit.
    pub u_max: f64,
    /// Control period (s).
    pub period: f64,
    /// Observer bandwidth (rad/s).
    pub estimator_bandwidth: f64,
    /// The observer's input gain b0 (`estimator_input_gain`; None: max b_j).
    pub estimator_input_gain: Option<f64>,
    /// γ̄.
    pub gamma_bar: f64,
    /// σ (1/s).
    pub sigma: f64,
    /// `source.output`, if the linearizer wrote it: the premise must be that output.
    pub source_output: Option<String>,
    /// `measurements.y_noise`: standard deviation of the y measurement per sample.
    pub y_noise: Option<f64>,
    /// The measured derivatives, in increasing order (none: z2…zn are estimated from y alone).
    pub measured: Vec<MeasuredDerivative>,
    /// The identification of the input gain (None: b_j as the file gives them).
    pub input_gain_id: Option<InputGainId>,
}

type Table = toml::Table;
type Value = toml::Value;

/// Python's `repr` of a TOML value, as the Python checker prints it in its messages.
pub fn py_repr(v: &Value) -> String {
    match v {
        Value::String(s) => {
            if s.contains('\'') && !s.contains('"') {
                format!("\"{s}\"")
            } else {
                format!("'{}'", s.replace('\\', "\\\\").replace('\'', "\\'"))
            }
        }
        Value::Integer(i) => i.to_string(),
        Value::Float(f) => py_float(*f),
        Value::Boolean(b) => if *b { "True" } else { "False" }.to_string(),
        Value::Array(a) => {
            let items: Vec<String> = a.iter().map(py_repr).collect();
            format!("[{}]", items.join(", "))
        }
        Value::Table(t) => {
            let items: Vec<String> = t
                .iter()
                .map(|(k, v)| format!("{}: {}", py_repr(&Value::String(k.clone())), py_repr(v)))
                .collect();
            format!("{{{}}}", items.join(", "))
        }
        Value::Datetime(d) => d.to_string(),
    }
}

/// Python's `repr` of a float: the shortest round-trip digits, scientific below 1e-4 and from
/// 1e16 on (`1e-05`, `1e+16`).
pub fn py_float(f: f64) -> String {
    if f.is_nan() {
        return "nan".into();
    }
    if f.is_infinite() {
        return if f > 0.0 { "inf" } else { "-inf" }.into();
    }
    if f == 0.0 {
        return if f.is_sign_negative() { "-0.0" } else { "0.0" }.into();
    }
    let sci = format!("{f:e}");
    let (mant, exp) = sci.split_once('e').unwrap_or((&sci, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    if (-4..16).contains(&exp) {
        let s = format!("{f}");
        if s.contains('.') {
            s
        } else {
            format!("{s}.0")
        }
    } else {
        let sign = if exp < 0 { '-' } else { '+' };
        format!("{mant}e{sign}{:02}", exp.abs())
    }
}

fn number(v: &Value) -> Option<f64> {
    match v {
        Value::Integer(i) => Some(*i as f64),
        Value::Float(f) => Some(*f),
        _ => None,
    }
}

fn err<T>(key: impl Into<String>, message: impl Into<String>) -> Result<T, ModelFileError> {
    Err(ModelFileError::new(key, message))
}

/// A finite number, optionally > lo (`open`) or >= lo.
fn finite(key: &str, v: &Value, lo: Option<(f64, bool)>) -> Result<f64, ModelFileError> {
    let Some(x) = number(v).filter(|x| x.is_finite()) else {
        return err(key, format!("expected a finite number, got {}", py_repr(v)));
    };
    if let Some((lo, open)) = lo {
        if if open { x <= lo } else { x < lo } {
            let op = if open { ">" } else { ">=" };
            return err(
                key,
                format!("must be {op} {}, got {}", py_float(lo), py_repr(v)),
            );
        }
    }
    Ok(x)
}

fn is_identifier(s: &str) -> bool {
    let mut c = s.chars();
    matches!(c.next(), Some(ch) if ch == '_' || ch.is_ascii_alphabetic())
        && c.all(|ch| ch == '_' || ch.is_ascii_alphanumeric())
}

/// Parse and check a model file's text (`design`: also the design keys). The first error names
/// its key, in the order `python/ts_model.py::check` looks.
pub fn parse(text: &str, design: bool) -> Result<TsModel, ModelFileError> {
    let table: Table = text.parse().map_err(|e: toml::de::Error| {
        let msg = e.to_string();
        let first = msg.lines().next().unwrap_or("").trim().to_string();
        ModelFileError::new("(file)", format!("not TOML: {first}"))
    })?;
    check(&table, design)
}

/// Check a parsed file (see [`parse`]).
pub fn check(m: &Table, design: bool) -> Result<TsModel, ModelFileError> {
    for k in m.keys() {
        let known = |list: &[&str]| list.contains(&k.as_str());
        if !known(&PLANT_KEYS) && !known(&DESIGN_KEYS) && !known(&OPTIONAL_KEYS) {
            let all: Vec<&str> = PLANT_KEYS
                .iter()
                .chain(&DESIGN_KEYS)
                .chain(&OPTIONAL_KEYS)
                .copied()
                .collect();
            return err(
                k.as_str(),
                format!("unknown key (the keys are: {})", all.join(", ")),
            );
        }
    }
    let required: Vec<&str> = ["name", "order", "premise", "rule"]
        .into_iter()
        .chain(if design { DESIGN_KEYS.to_vec() } else { vec![] })
        .collect();
    for k in required {
        if !m.contains_key(k) {
            let where_ = if DESIGN_KEYS.contains(&k) {
                " (a design key: yours to add, see docs/ts-model.md)"
            } else {
                ""
            };
            return err(k, format!("missing{where_}"));
        }
    }
    let name = match &m["name"] {
        Value::String(s) if is_identifier(s) => s.clone(),
        v => {
            return err(
                "name",
                format!(
                    "must be an identifier [A-Za-z_][A-Za-z0-9_]*, got {}",
                    py_repr(v)
                ),
            )
        }
    };
    let n = match &m["order"] {
        Value::Integer(i) if (1..=MAX_ORDER as i64).contains(i) => *i as usize,
        v => {
            return err(
                "order",
                format!("must be an integer 1..{MAX_ORDER}, got {}", py_repr(v)),
            )
        }
    };
    let premise = match &m["premise"] {
        Value::String(s) if !s.is_empty() => s.clone(),
        _ => return err("premise", "must be a non-empty string (a variable name)"),
    };
    let rules_v = match &m["rule"] {
        Value::Array(a) if (1..=MAX_RULES).contains(&a.len()) => a,
        _ => return err("rule", format!("expected 1..{MAX_RULES} [[rule]] tables")),
    };
    let mut rules = Vec::with_capacity(rules_v.len());
    for (j, r) in rules_v.iter().enumerate() {
        let key = format!("rule[{}]", j + 1);
        let Value::Table(r) = r else {
            return err(key, "expected a [[rule]] table");
        };
        for k in r.keys() {
            if !RULE_KEYS.contains(&k.as_str()) {
                return err(
                    format!("{key}.{k}"),
                    format!("unknown key (a rule has {})", RULE_KEYS.join(", ")),
                );
            }
        }
        for k in ["a", "b", "membership"] {
            if !r.contains_key(k) {
                return err(format!("{key}.{k}"), "missing");
            }
        }
        let a_v = match &r["a"] {
            Value::Array(a) if a.len() == n => a,
            Value::Array(a) => {
                return err(
                    format!("{key}.a"),
                    format!("expected {n} numbers (order = {n}), got {}", a.len()),
                )
            }
            v => {
                return err(
                    format!("{key}.a"),
                    format!("expected {n} numbers (order = {n}), got {}", py_repr(v)),
                )
            }
        };
        let mut a = [0.0; MAX_ORDER];
        for (i, v) in a_v.iter().enumerate() {
            a[i] = finite(&format!("{key}.a[{}]", i + 1), v, None)?;
        }
        let b = finite(&format!("{key}.b"), &r["b"], Some((0.0, true)))?;
        let point = match r.get("point") {
            Some(v) => Some(finite(&format!("{key}.point"), v, None)?),
            None => None,
        };
        let membership = check_membership(&format!("{key}.membership"), &r["membership"])?;
        rules.push(Rule {
            a,
            b,
            point,
            membership,
        });
    }
    let premise_range = check_coverage(m, &rules)?;
    let mut model = TsModel {
        name,
        order: n,
        premise,
        premise_range,
        rules,
        omega0: f64::NAN,
        pattern: Pattern::Binomial,
        u_max: f64::NAN,
        period: f64::NAN,
        estimator_bandwidth: f64::NAN,
        estimator_input_gain: None,
        gamma_bar: f64::NAN,
        sigma: f64::NAN,
        source_output: None,
        y_noise: None,
        measured: Vec::new(),
        input_gain_id: None,
    };
    if design {
        check_design(m, &mut model)?;
    }
    if let Some(s) = m.get("source") {
        let Value::Table(s) = s else {
            return err("source", "expected a table");
        };
        if let Some(Value::String(o)) = s.get("output") {
            model.source_output = Some(o.clone());
        }
    }
    Ok(model)
}

fn check_membership(key: &str, v: &Value) -> Result<Membership, ModelFileError> {
    let Value::Table(m) = v else {
        return err(key, "expected a table { type = ..., parameters = [...] }");
    };
    let t = m.get("type");
    let is_sector = matches!(t, Some(Value::String(s)) if s == "sector");
    for k in m.keys() {
        let allowed =
            k == "type" || k == "parameters" || (is_sector && (k == "function" || k == "side"));
        if !allowed {
            return err(format!("{key}.{k}"), "unknown key");
        }
    }
    let t = match t {
        Some(Value::String(s)) if MEMBERSHIP_TYPES.contains(&s.as_str()) => s.as_str(),
        other => {
            let got = other.map_or("None".to_string(), py_repr);
            return err(
                format!("{key}.type"),
                format!("must be one of {}, got {got}", MEMBERSHIP_TYPES.join(", ")),
            );
        }
    };
    let want = match t {
        "triangular" => 3,
        "trapezoidal" => 4,
        "gaussian" => 2,
        _ => 1,
    };
    let pk = format!("{key}.parameters");
    let p: Vec<f64> = match m.get("parameters") {
        Some(Value::Array(a)) if a.len() == want && a.iter().all(|v| number(v).is_some()) => {
            a.iter().filter_map(number).collect()
        }
        other => {
            let got = other.map_or("None".to_string(), py_repr);
            return err(pk, format!("{t} takes {want} numbers, got {got}"));
        }
    };
    if p.iter().any(|v| v.is_nan()) {
        return err(pk, "NaN");
    }
    match t {
        "triangular" => {
            let (l, c, r) = (p[0], p[1], p[2]);
            if !(c.is_finite() && l <= c && c <= r && l < r) {
                return err(pk, "triangular [left, peak, right] needs a finite peak, left <= peak <= right and left < right");
            }
            Ok(Membership::Triangular([l, c, r]))
        }
        "trapezoidal" => {
            let (a, b, c, d) = (p[0], p[1], p[2], p[3]);
            if !(a <= b && b <= c && c <= d && a < d && (b.is_finite() || c.is_finite())) {
                return err(
                    pk,
                    "trapezoidal [a, b, c, d] needs a <= b <= c <= d, a < d and a finite plateau end",
                );
            }
            if (b.is_infinite() && b != a) || (c.is_infinite() && c != d) {
                return err(pk, "only a = b = -inf or c = d = +inf may be infinite");
            }
            Ok(Membership::Trapezoidal([a, b, c, d]))
        }
        "gaussian" => {
            if !(p[0].is_finite() && p[1].is_finite() && p[1] > 0.0) {
                return err(
                    pk,
                    "gaussian [centre, sigma] needs a finite centre and a finite sigma > 0",
                );
            }
            Ok(Membership::Gaussian([p[0], p[1]]))
        }
        _ => {
            let omega = p[0];
            if !(0.0 < omega && omega < std::f64::consts::PI) {
                return err(
                    pk,
                    "sector [omega] needs 0 < omega < pi (sin(x)/x must stay positive on the sector)",
                );
            }
            match m.get("function") {
                Some(Value::String(s)) if s == "sin" => {}
                other => {
                    let got = other.map_or("None".to_string(), py_repr);
                    return err(
                        format!("{key}.function"),
                        format!("only \"sin\" is defined, got {got}"),
                    );
                }
            }
            let upper = match m.get("side") {
                Some(Value::String(s)) if s == "upper" => true,
                Some(Value::String(s)) if s == "lower" => false,
                other => {
                    let got = other.map_or("None".to_string(), py_repr);
                    return err(
                        format!("{key}.side"),
                        format!("must be \"upper\" or \"lower\", got {got}"),
                    );
                }
            };
            Ok(Membership::Sector { omega, upper })
        }
    }
}

/// Σμ > 0 on premise_range (default: from the first to the last breakpoint); the range.
fn check_coverage(m: &Table, rules: &[Rule]) -> Result<(f64, f64), ModelFileError> {
    let mut bps: Vec<f64> = rules
        .iter()
        .flat_map(|r| r.membership.breakpoints())
        .collect();
    bps.sort_by(f64::total_cmp);
    bps.dedup();
    let (lo, hi) = if let Some(pr) = m.get("premise_range") {
        let ok = match pr {
            Value::Array(a) if a.len() == 2 => {
                let v: Vec<Option<f64>> = a.iter().map(number).collect();
                match (v[0], v[1]) {
                    (Some(l), Some(h)) if l.is_finite() && h.is_finite() && l < h => Some((l, h)),
                    _ => None,
                }
            }
            _ => None,
        };
        match ok {
            Some(r) => r,
            None => {
                return err(
                    "premise_range",
                    format!("expected [low, high] with low < high, got {}", py_repr(pr)),
                )
            }
        }
    } else {
        let (lo, hi) = (bps[0], bps[bps.len() - 1]);
        if lo == hi {
            (lo - 1.0, hi + 1.0)
        } else {
            (lo, hi)
        }
    };
    let step = (hi - lo) / (COVERAGE_POINTS - 1) as f64;
    let grid = (0..COVERAGE_POINTS)
        .map(|i| {
            if i == COVERAGE_POINTS - 1 {
                hi
            } else {
                lo + i as f64 * step
            }
        })
        .chain(bps.iter().copied().filter(|v| lo <= *v && *v <= hi));
    let (mut gap_lo, mut gap_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for x in grid {
        let sum: f64 = rules.iter().map(|r| r.membership.value(x)).sum();
        if sum <= 1e-12 {
            gap_lo = gap_lo.min(x);
            gap_hi = gap_hi.max(x);
        }
    }
    if gap_lo <= gap_hi {
        return err(
            "rule",
            format!(
                "the memberships leave the premise uncovered (no rule active) on [{}, {}] within [{}, {}]",
                py_float(gap_lo),
                py_float(gap_hi),
                py_float(lo),
                py_float(hi)
            ),
        );
    }
    Ok((lo, hi))
}

/// The sub-table `name`, refused unless it is a table whose keys are among `keys`.
fn sub_table<'a>(m: &'a Table, name: &str, keys: &[&str]) -> Result<&'a Table, ModelFileError> {
    let Value::Table(t) = &m[name] else {
        return err(
            name,
            format!("expected a table {{ {} = ... }}", keys.join(" = ..., ")),
        );
    };
    for k in t.keys() {
        if !keys.contains(&k.as_str()) {
            return err(
                format!("{name}.{k}"),
                format!("unknown key ({})", keys.join(", ")),
            );
        }
    }
    Ok(t)
}

fn check_design(m: &Table, model: &mut TsModel) -> Result<(), ModelFileError> {
    let r = sub_table(m, "reference", &["omega0", "pattern"])?;
    let Some(w) = r.get("omega0") else {
        return err("reference.omega0", "missing");
    };
    model.omega0 = finite("reference.omega0", w, Some((0.0, true)))?;
    model.pattern = match r.get("pattern") {
        Some(Value::String(s)) if s == "paper" => Pattern::Paper,
        Some(Value::String(s)) if s == "binomial" => Pattern::Binomial,
        Some(Value::String(s)) if s == "butterworth" => Pattern::Butterworth,
        other => {
            let got = other.map_or("None".to_string(), py_repr);
            return err(
                "reference.pattern",
                format!(
                    "must be one of {}, got {got}",
                    REFERENCE_PATTERNS.join(", ")
                ),
            );
        }
    };
    if model.pattern == Pattern::Paper && model.order != 4 {
        return err(
            "reference.pattern",
            format!(
                "\"paper\" is defined for order 4 only (order = {}); use binomial or butterworth",
                model.order
            ),
        );
    }
    model.u_max = finite("u_max", &m["u_max"], Some((0.0, true)))?;
    model.period = finite("period", &m["period"], Some((0.0, true)))?;
    model.estimator_bandwidth = finite(
        "estimator_bandwidth",
        &m["estimator_bandwidth"],
        Some((0.0, true)),
    )?;
    if let Some(v) = m.get("estimator_input_gain") {
        model.estimator_input_gain = Some(finite("estimator_input_gain", v, Some((0.0, true)))?);
    }
    let ad = sub_table(m, "adaptation", &ADAPTATION_KEYS)?;
    let get = |k: &str| -> Result<f64, ModelFileError> {
        let key = format!("adaptation.{k}");
        match ad.get(k) {
            None => err(key, "missing"),
            Some(v) => finite(&key, v, Some((0.0, false))),
        }
    };
    model.gamma_bar = get("gamma_bar")?;
    model.sigma = get("sigma")?;
    model.input_gain_id = check_input_gain_id(ad)?;
    if m.contains_key("measurements") {
        check_measurements(m, model)?;
    }
    Ok(())
}

/// A pair [low, high] of finite numbers, `ok(low, high)`, or the error at `key` with `want`.
fn pair(
    key: &str,
    v: &Value,
    want: &str,
    ok: impl Fn(f64, f64) -> bool,
) -> Result<(f64, f64), ModelFileError> {
    if let Value::Array(a) = v {
        if a.len() == 2 {
            if let (Some(l), Some(h)) = (number(&a[0]), number(&a[1])) {
                if l.is_finite() && h.is_finite() && ok(l, h) {
                    return Ok((l, h));
                }
            }
        }
    }
    err(
        key,
        format!("expected [low, high] with {want}, got {}", py_repr(v)),
    )
}

/// `input_gain_range` turns the identification on; `input_gain_band` and `input_gain_memory`
/// are required with it and refused without it.
fn check_input_gain_id(ad: &Table) -> Result<Option<InputGainId>, ModelFileError> {
    let Some(r) = ad.get("input_gain_range") else {
        for k in ["input_gain_band", "input_gain_memory"] {
            if ad.contains_key(k) {
                return err(
                    "adaptation.input_gain_range",
                    format!("missing ({k} belongs to the identification it turns on)"),
                );
            }
        }
        return Ok(None);
    };
    let range = pair(
        "adaptation.input_gain_range",
        r,
        "0 < low <= 1 <= high (factors on the rules' b)",
        |l, h| 0.0 < l && l <= 1.0 && 1.0 <= h,
    )?;
    let Some(b) = ad.get("input_gain_band") else {
        return err(
            "adaptation.input_gain_band",
            "missing (with input_gain_range)",
        );
    };
    let band = pair(
        "adaptation.input_gain_band",
        b,
        "0 < low < high (rad/s)",
        |l, h| 0.0 < l && l < h,
    )?;
    let Some(t) = ad.get("input_gain_memory") else {
        return err(
            "adaptation.input_gain_memory",
            "missing (with input_gain_range)",
        );
    };
    let memory = finite("adaptation.input_gain_memory", t, Some((0.0, true)))?;
    Ok(Some(InputGainId {
        range,
        band,
        memory,
    }))
}

/// `[measurements]`: `y_noise` > 0 and `derivatives`, a list of `{ order = k, noise = s }` with
/// k in 1..n−1 (each once) and s ≥ 0; y_noise is required with a derivative (the derivatives'
/// noise is weighed against it).
fn check_measurements(m: &Table, model: &mut TsModel) -> Result<(), ModelFileError> {
    let t = sub_table(m, "measurements", &MEASUREMENT_KEYS)?;
    if let Some(v) = t.get("y_noise") {
        model.y_noise = Some(finite("measurements.y_noise", v, Some((0.0, true)))?);
    }
    let Some(d) = t.get("derivatives") else {
        return Ok(());
    };
    let dk = "measurements.derivatives";
    let Value::Array(list) = d else {
        return err(
            dk,
            format!(
                "expected a list of {{ order = k, noise = s }} tables, got {}",
                py_repr(d)
            ),
        );
    };
    let n = model.order;
    if !list.is_empty() && n == 1 {
        return err(dk, "order = 1: z = [y] has no derivative to measure");
    }
    let mut measured: Vec<(usize, MeasuredDerivative)> = Vec::with_capacity(list.len());
    for (i, e) in list.iter().enumerate() {
        let key = format!("{dk}[{}]", i + 1);
        let Value::Table(e) = e else {
            return err(
                key,
                format!(
                    "expected a table {{ order = k, noise = s }}, got {}",
                    py_repr(e)
                ),
            );
        };
        for k in e.keys() {
            if !DERIVATIVE_KEYS.contains(&k.as_str()) {
                return err(
                    format!("{key}.{k}"),
                    format!("unknown key ({})", DERIVATIVE_KEYS.join(", ")),
                );
            }
        }
        for k in DERIVATIVE_KEYS {
            if !e.contains_key(k) {
                return err(format!("{key}.{k}"), "missing");
            }
        }
        let order = match &e["order"] {
            Value::Integer(k) if (1..n as i64).contains(k) => *k as usize,
            v => {
                return err(
                    format!("{key}.order"),
                    format!(
                    "must be an integer 1..{} (a derivative of y below the order n = {n}), got {}",
                    n - 1,
                    py_repr(v)
                ),
                )
            }
        };
        if let Some((first, _)) = measured.iter().find(|(_, d)| d.order == order) {
            return err(
                format!("{key}.order"),
                format!("derivative {order} is declared twice (also {dk}[{first}])"),
            );
        }
        let noise = finite(&format!("{key}.noise"), &e["noise"], Some((0.0, false)))?;
        measured.push((i + 1, MeasuredDerivative { order, noise }));
    }
    if !measured.is_empty() && model.y_noise.is_none() {
        return err(
            "measurements.y_noise",
            "missing (the measured derivatives' noise is weighed against the noise of y)",
        );
    }
    let mut measured: Vec<MeasuredDerivative> = measured.into_iter().map(|(_, d)| d).collect();
    measured.sort_by_key(|d| d.order);
    model.measured = measured;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A model file the checker accepts (shared with tests/ts_model_file.rs).
    const GOOD: &str = include_str!("../../tests/data/ts_model_good.toml");

    #[test]
    fn the_good_file_is_read() {
        let m = parse(GOOD, true).unwrap();
        assert_eq!(
            (m.name.as_str(), m.order, m.rules.len()),
            ("Pendulum", 2, 2)
        );
        assert_eq!(m.premise_range, (-1.0, 2.0));
        assert_eq!(m.rules[1].a[..2], [9.8, -0.1]);
        assert_eq!(m.pattern, Pattern::Binomial);
    }

    #[test]
    fn errors_name_the_key_with_the_python_wording() {
        let cases = [
            ("a = [-9.8, -0.1]", "a = [1.0, 2.0, 3.0]", "rule[1].a: expected 2 numbers (order = 2), got 3"),
            ("b = 4.0\nmembership = { type = \"trap", "b = -1.0\nmembership = { type = \"trap", "rule[1].b: must be > 0.0, got -1.0"),
            ("period = 1e-3", "period = 0", "period: must be > 0.0, got 0"),
            ("period = 1e-3", "period = 1e-5\nperiode = 1", "periode: unknown key (the keys are: name, order, premise, premise_range, rule, source, reference, u_max, period, estimator_bandwidth, adaptation, estimator_input_gain, measurements)"),
            ("[reference]\nomega0 = 20.0\npattern = \"binomial\"\n", "", "reference: missing (a design key: yours to add, see docs/ts-model.md)"),
            ("order = 2", "order = 2.0", "order: must be an integer 1..8, got 2.0"),
            ("parameters = [2.0, 0.8]", "parameters = [1.5, 2.0, 3.0]", "rule[2].membership.parameters: gaussian takes 2 numbers, got [1.5, 2.0, 3.0]"),
        ];
        for (from, to, want) in cases {
            let text = GOOD.replacen(from, to, 1);
            assert_ne!(text, GOOD, "{from}");
            let e = parse(&text, true).unwrap_err();
            assert_eq!(e.to_string(), want);
        }
        let gap = GOOD.replacen(
            "{ type = \"gaussian\", parameters = [2.0, 0.8] }",
            "{ type = \"triangular\", parameters = [1.5, 2.0, 3.0] }",
            1,
        );
        let e = parse(&gap, true).unwrap_err();
        assert_eq!(e.key, "rule");
        assert!(
            e.message.starts_with(
                "the memberships leave the premise uncovered (no rule active) on [1.0"
            ),
            "{e}"
        );
        assert!(parse("order = [", true)
            .unwrap_err()
            .to_string()
            .starts_with("(file): not TOML"));
    }

    #[test]
    fn python_float_repr() {
        for (x, s) in [
            (1e-5, "1e-05"),
            (1e16, "1e+16"),
            (1.5e300, "1.5e+300"),
            (0.0001, "0.0001"),
            (123.0, "123.0"),
            (-0.5, "-0.5"),
            (1e15, "1000000000000000.0"),
            (f64::NEG_INFINITY, "-inf"),
        ] {
            assert_eq!(py_float(x), s);
        }
    }
}
