//! A parameter as the domain (`control`, `plant`) owns it: the name it is known by, its default
//! and the range of values it accepts, with the message that refuses a value outside it.
//!
//! The domain writes each number here once; its `Default` impls and `validate` methods read
//! them, and the FMU declarations (`src/models/declarations.rs`) publish the same constants as
//! start values and min/max. The name is the FMU variable's, so a refusal reads the same whether
//! it comes from Rust or through an FMU. Dependency-free (std only): `build.rs` compiles it.

/// One end of a [`Range`]; `exclusive` refuses the end value itself (an XML min/max is
/// inclusive, so it states the closed hull of the range).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bound {
    /// Where the range ends.
    pub value: f64,
    /// Whether `value` itself is outside the range.
    pub exclusive: bool,
}

/// The values a parameter accepts: an optional lower and upper end, and why (appended to the
/// refusal). Every range refuses non-finite values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// Lower end, if any.
    pub min: Option<Bound>,
    /// Upper end, if any.
    pub max: Option<Bound>,
    /// Appended to the refusal message (why the range is what it is); usually empty.
    pub reason: &'static str,
}

impl Range {
    /// Every finite value.
    pub const ANY: Range = Range {
        min: None,
        max: None,
        reason: "",
    };

    /// Values must be > `min`.
    pub const fn above(mut self, min: f64) -> Self {
        self.min = Some(Bound {
            value: min,
            exclusive: true,
        });
        self
    }

    /// Values must be >= `min`.
    pub const fn at_least(mut self, min: f64) -> Self {
        self.min = Some(Bound {
            value: min,
            exclusive: false,
        });
        self
    }

    /// Values must be < `max`.
    pub const fn below(mut self, max: f64) -> Self {
        self.max = Some(Bound {
            value: max,
            exclusive: true,
        });
        self
    }

    /// Values must be <= `max`.
    pub const fn at_most(mut self, max: f64) -> Self {
        self.max = Some(Bound {
            value: max,
            exclusive: false,
        });
        self
    }

    /// Why the range holds, appended to the message that refuses a value.
    pub const fn because(mut self, reason: &'static str) -> Self {
        self.reason = reason;
        self
    }

    /// Whether `v` lies in the range (NaN and infinities never do).
    pub fn contains(&self, v: f64) -> bool {
        v.is_finite()
            && self
                .min
                .is_none_or(|b| v > b.value || (!b.exclusive && v == b.value))
            && self
                .max
                .is_none_or(|b| v < b.value || (!b.exclusive && v == b.value))
    }

    /// Refuse a value outside the range, naming the parameter `name` first so an FMU can pass
    /// the message straight to its user: "omega0 = 0 must lie in (0, 80]".
    pub fn check(&self, name: &str, v: f64) -> Result<(), String> {
        if !v.is_finite() {
            return Err(format!("{name} = {v} is not finite"));
        }
        if self.contains(v) {
            return Ok(());
        }
        let verb = if self.min.is_some() && self.max.is_some() {
            "lie in"
        } else {
            "be"
        };
        Err(format!(
            "{name} = {v} must {verb} {}{}",
            self.text(),
            self.reason
        ))
    }

    /// The range as a reader writes it: "> 0", ">= 0", "(0, 3.14)", or "" if unbounded.
    pub fn text(&self) -> String {
        let open = |b: Bound, o, c| if b.exclusive { o } else { c };
        match (self.min, self.max) {
            (Some(lo), None) => format!("{} {}", open(lo, ">", ">="), lo.value),
            (None, Some(hi)) => format!("{} {}", open(hi, "<", "<="), hi.value),
            (Some(lo), Some(hi)) => format!(
                "{}{}, {}{}",
                open(lo, "(", "["),
                lo.value,
                hi.value,
                open(hi, ")", "]")
            ),
            (None, None) => String::new(),
        }
    }
}

/// A named parameter with its default and valid range. `T` is `f64` for reals, `i32` for
/// integers and enumeration items (1-based), `bool` for switches (whose range is [`Range::ANY`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Param<T> {
    /// The FMU variable name, which every refusal starts with.
    pub name: &'static str,
    /// The value used when nobody sets one.
    pub default: T,
    /// The values accepted.
    pub range: Range,
}

impl<T: Copy> Param<T> {
    /// A parameter accepting every finite value.
    pub const fn new(name: &'static str, default: T) -> Self {
        Param {
            name,
            default,
            range: Range::ANY,
        }
    }

    /// Values must be > `min`.
    pub const fn above(mut self, min: f64) -> Self {
        self.range = self.range.above(min);
        self
    }

    /// Values must be >= `min`.
    pub const fn at_least(mut self, min: f64) -> Self {
        self.range = self.range.at_least(min);
        self
    }

    /// Values must be < `max`.
    pub const fn below(mut self, max: f64) -> Self {
        self.range = self.range.below(max);
        self
    }

    /// Values must be <= `max`.
    pub const fn at_most(mut self, max: f64) -> Self {
        self.range = self.range.at_most(max);
        self
    }

    /// Why the range holds, appended to the refusal.
    pub const fn because(mut self, reason: &'static str) -> Self {
        self.range = self.range.because(reason);
        self
    }
}

impl Param<f64> {
    /// Refuse `v` if it lies outside the range (message starts with the name).
    pub fn check(&self, v: f64) -> Result<(), String> {
        self.range.check(self.name, v)
    }

    /// `check` for each (parameter, value) pair; the first refusal is the answer.
    pub fn check_all(pairs: &[(Param<f64>, f64)]) -> Result<(), String> {
        pairs.iter().try_for_each(|(p, v)| p.check(*v))
    }
}

impl Param<i32> {
    /// Refuse `v` if it lies outside the range (message starts with the name).
    pub fn check(&self, v: i32) -> Result<(), String> {
        self.range.check(self.name, f64::from(v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refusals_name_the_parameter_and_state_the_range() {
        let p = Param::new("omega0", 40.0).above(0.0).at_most(80.0);
        assert_eq!(p.check(40.0), Ok(()));
        assert_eq!(p.check(80.0), Ok(()));
        assert_eq!(
            p.check(0.0),
            Err("omega0 = 0 must lie in (0, 80]".to_string())
        );
        assert_eq!(
            p.check(f64::NAN),
            Err("omega0 = NaN is not finite".to_string())
        );
        let q = Param::new("Omega", 2.85)
            .above(0.0)
            .below(3.5)
            .because(": why");
        assert_eq!(
            q.check(3.5),
            Err("Omega = 3.5 must lie in (0, 3.5): why".to_string())
        );
        let n = Param::new("counts", 0).at_least(0.0);
        assert_eq!(n.check(-1), Err("counts = -1 must be >= 0".to_string()));
        assert_eq!(Range::ANY.check("x", f64::MAX), Ok(()));
        assert_eq!(Range::ANY.at_most(1.0).text(), "<= 1");
    }
}
