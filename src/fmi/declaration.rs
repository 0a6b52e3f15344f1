//! Variables declared once, as `const` data: name, value reference, causality, variability,
//! initial, type, unit, description, start and range. Everything else derives from these
//! declarations: the XML, the value-reference dispatch, start values, parameter validation,
//! the documentation and the tables of docs/interfaces.md. The domain's parameters (`control/`,
//! `plant/`) bring their name, default and range as a `crate::param::Param` (`Decl::real_param` and
//! siblings), so those numbers are written once, in the domain.
//!
//! A declaration's value reference is relative to the *block* it belongs to (a group of
//! variables that several models share, e.g. the plant parameters); a model places each block
//! at an explicit base per base type, so the value reference a master sees is
//! `base + declared value reference`, fixed by the declarations and never by their order.

use super::vocabulary::{BaseType, Causality, EnumType, Initial, VarType, Variability};

pub use crate::param::Bound;
use crate::param::{Param, Range};

/// A scalar, or an array declared by one template (`{1}`, `{2}` in the description stand for
/// the 1-based indices); elements take consecutive value references in row-major order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// One variable, named as declared.
    Scalar,
    /// `n` variables `name[1]` .. `name[n]`.
    Vector(u32),
    /// `rows` x `cols` variables `name[j,i]`, row-major.
    Matrix(u32, u32),
}

impl Shape {
    /// The number of scalar variables (and value references) the declaration stands for.
    pub const fn count(self) -> u32 {
        match self {
            Shape::Scalar => 1,
            Shape::Vector(n) => n,
            Shape::Matrix(r, c) => r * c,
        }
    }
}

/// One declared variable (or array of them, see `shape`): everything the interface, the XML and
/// the value checks need, built in `const` by the constructors and builders below.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Decl {
    /// The FMU variable name (an array's without indices); public interface, never renamed.
    pub name: &'static str,
    /// Relative to the block's base for this variable's base type.
    pub vr: u32,
    /// Real, Integer, Boolean or an enumeration type.
    pub var_type: VarType,
    /// Parameter, input, output or local (a derivative).
    pub causality: Causality,
    /// Fixed, tunable, discrete or continuous; derived from causality and type unless set.
    pub variability: Variability,
    /// Exact (has a start value) or calculated, where FMI wants it stated.
    pub initial: Option<Initial>,
    /// Booleans as 0/1, Integers and enumerations as their integer value.
    pub start: Option<f64>,
    /// The unit (one of the model's `UnitDef`s).
    pub unit: Option<&'static str>,
    /// What the variable is, for the XML and the documentation (`{1}`, `{2}`: array indices).
    pub description: &'static str,
    /// Lower end of the accepted range.
    pub min: Option<Bound>,
    /// Upper end of the accepted range.
    pub max: Option<Bound>,
    /// Appended to the range-violation message (why the range is what it is).
    pub reason: &'static str,
    /// Scalar, vector or matrix.
    pub shape: Shape,
    /// Model Exchange: the name of the continuous state this variable is the derivative of.
    pub derivative_of: Option<&'static str>,
    /// This parameter is the interval of the model's periodic input clock: the model samples
    /// its inputs and updates its outputs once per interval (FMI 3.0 Scheduled Execution).
    pub sample_period: bool,
}

impl Decl {
    const fn new(name: &'static str, vr: u32, var_type: VarType, causality: Causality) -> Self {
        let (variability, initial) = match (causality, var_type) {
            (Causality::Parameter, _) => (Variability::Fixed, Some(Initial::Exact)),
            (Causality::Output, VarType::Real) => {
                (Variability::Continuous, Some(Initial::Calculated))
            }
            (Causality::Output, _) => (Variability::Discrete, Some(Initial::Calculated)),
            (_, VarType::Real) => (Variability::Continuous, None),
            _ => (Variability::Discrete, None),
        };
        Decl {
            name,
            vr,
            var_type,
            causality,
            variability,
            initial,
            start: None,
            unit: None,
            description: "",
            min: None,
            max: None,
            reason: "",
            shape: Shape::Scalar,
            derivative_of: None,
            sample_period: false,
        }
    }

    /// A continuous Real input with its start value.
    pub const fn input(name: &'static str, vr: u32, start: f64) -> Self {
        Self::new(name, vr, VarType::Real, Causality::Input).start(start)
    }

    /// A continuous Real output, calculated by the FMU (no start value).
    pub const fn output(name: &'static str, vr: u32) -> Self {
        Self::new(name, vr, VarType::Real, Causality::Output)
    }

    /// The time derivative of the continuous state named `state` (a calculated local), which
    /// makes that state a Model Exchange state.
    pub const fn derivative(name: &'static str, vr: u32, state: &'static str) -> Self {
        let mut d = Self::new(name, vr, VarType::Real, Causality::Local);
        d.initial = Some(Initial::Calculated);
        d.derivative_of = Some(state);
        d
    }

    /// A fixed Real parameter.
    pub const fn parameter(name: &'static str, vr: u32, start: f64) -> Self {
        Self::new(name, vr, VarType::Real, Causality::Parameter).start(start)
    }

    /// A fixed Boolean parameter.
    pub const fn boolean(name: &'static str, vr: u32, start: bool) -> Self {
        let s = if start { 1.0 } else { 0.0 };
        Self::new(name, vr, VarType::Boolean, Causality::Parameter).start(s)
    }

    /// A fixed Integer parameter.
    pub const fn integer(name: &'static str, vr: u32, start: i32) -> Self {
        Self::new(name, vr, VarType::Integer, Causality::Parameter).start(start as f64)
    }

    /// A fixed enumeration parameter; `start` is the 1-based item number.
    pub const fn enumeration(
        name: &'static str,
        vr: u32,
        ty: &'static EnumType,
        start: i32,
    ) -> Self {
        Self::new(name, vr, VarType::Enumeration(ty), Causality::Parameter).start(start as f64)
    }

    /// A fixed Real parameter with the name, default and range the domain owns.
    pub const fn real_param(p: Param<f64>, vr: u32) -> Self {
        Self::parameter(p.name, vr, p.default).range(p.range)
    }

    /// A fixed Boolean parameter with the name and default the domain owns.
    pub const fn bool_param(p: Param<bool>, vr: u32) -> Self {
        Self::boolean(p.name, vr, p.default)
    }

    /// A fixed Integer parameter with the name, default and range the domain owns.
    pub const fn int_param(p: Param<i32>, vr: u32) -> Self {
        Self::integer(p.name, vr, p.default).range(p.range)
    }

    /// A fixed enumeration parameter with the name and default item the domain owns.
    pub const fn enum_param(p: Param<i32>, vr: u32, ty: &'static EnumType) -> Self {
        Self::enumeration(p.name, vr, ty, p.default).range(p.range)
    }

    /// Values must lie in `range` (its ends and reason replace any declared before).
    pub const fn range(mut self, range: Range) -> Self {
        self.min = range.min;
        self.max = range.max;
        self.reason = range.reason;
        self
    }

    /// The declared range.
    pub const fn declared_range(&self) -> Range {
        Range {
            min: self.min,
            max: self.max,
            reason: self.reason,
        }
    }

    const fn start(mut self, start: f64) -> Self {
        self.start = Some(start);
        self
    }

    /// A master may change it between steps; the model re-checks it.
    pub const fn tunable(mut self) -> Self {
        self.variability = Variability::Tunable;
        self
    }

    /// The variable's unit.
    pub const fn unit(mut self, unit: &'static str) -> Self {
        self.unit = Some(unit);
        self
    }

    /// The variable's description.
    pub const fn doc(mut self, description: &'static str) -> Self {
        self.description = description;
        self
    }

    /// Values must be > `min`.
    pub const fn above(self, min: f64) -> Self {
        let r = self.declared_range().above(min);
        self.range(r)
    }

    /// Values must be >= `min`.
    pub const fn at_least(self, min: f64) -> Self {
        let r = self.declared_range().at_least(min);
        self.range(r)
    }

    /// Values must be < `max`.
    pub const fn below(self, max: f64) -> Self {
        let r = self.declared_range().below(max);
        self.range(r)
    }

    /// Values must be <= `max`.
    pub const fn at_most(self, max: f64) -> Self {
        let r = self.declared_range().at_most(max);
        self.range(r)
    }

    /// Why the range holds, appended to the message that refuses a value.
    pub const fn because(self, reason: &'static str) -> Self {
        let r = self.declared_range().because(reason);
        self.range(r)
    }

    /// The interval of the model's periodic input clock (a Real parameter, one per model).
    pub const fn sample_period(mut self) -> Self {
        self.sample_period = true;
        self
    }

    /// An array of `n` elements named `name[i]`.
    pub const fn vector(mut self, n: u32) -> Self {
        self.shape = Shape::Vector(n);
        self
    }

    /// A `rows` x `cols` array named `name[j,i]`.
    pub const fn matrix(mut self, rows: u32, cols: u32) -> Self {
        self.shape = Shape::Matrix(rows, cols);
        self
    }

    /// The start value of a Real (NaN if it has none: outputs).
    pub const fn real_start(&self) -> f64 {
        match self.start {
            Some(s) => s,
            None => f64::NAN,
        }
    }

    /// The start value of a Boolean.
    pub const fn bool_start(&self) -> bool {
        self.real_start() != 0.0
    }

    /// The start value of an Integer or enumeration.
    pub const fn int_start(&self) -> i32 {
        self.real_start() as i32
    }

    /// Refuse a value outside the declared range (and any non-finite Real), naming the
    /// variable first so the FMI layer can pass the message straight to the user.
    pub fn check(&self, v: f64) -> Result<(), String> {
        self.declared_range().check(self.name, v)
    }

    /// The declared range as a reader writes it: "> 0", ">= 0", "(0, 3.14)", or "" if none.
    pub fn range_text(&self) -> String {
        self.declared_range().text()
    }

    /// The scalar variables this declaration stands for: (name, value-reference offset,
    /// description). A scalar yields itself.
    pub fn expand(&self) -> Vec<(String, u32, String)> {
        let fill = |idx: &[u32]| {
            let mut d = self.description.to_string();
            for (k, i) in idx.iter().enumerate() {
                d = d.replace(&format!("{{{}}}", k + 1), &(i + 1).to_string());
            }
            d
        };
        match self.shape {
            Shape::Scalar => vec![(self.name.to_string(), 0, self.description.to_string())],
            Shape::Vector(n) => (0..n)
                .map(|i| (format!("{}[{}]", self.name, i + 1), i, fill(&[i])))
                .collect(),
            Shape::Matrix(r, c) => (0..r * c)
                .map(|k| {
                    let (j, i) = (k / c, k % c);
                    (
                        format!("{}[{},{}]", self.name, j + 1, i + 1),
                        k,
                        fill(&[j, i]),
                    )
                })
                .collect(),
        }
    }
}

/// Where a block sits in a model: the first value reference of each base type.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Base {
    /// First Real value reference.
    pub real: u32,
    /// First Integer (and enumeration) value reference.
    pub integer: u32,
    /// First Boolean value reference.
    pub boolean: u32,
}

impl Base {
    /// A block at the start of every value-reference space.
    pub const ZERO: Base = Base {
        real: 0,
        integer: 0,
        boolean: 0,
    };

    /// The bases of the three value-reference spaces.
    pub const fn new(real: u32, integer: u32, boolean: u32) -> Self {
        Base {
            real,
            integer,
            boolean,
        }
    }

    /// The base of the space `base` (Get/Set functions of one type share one space).
    pub const fn of(&self, base: BaseType) -> u32 {
        match base {
            BaseType::Real => self.real,
            BaseType::Integer => self.integer,
            BaseType::Boolean => self.boolean,
        }
    }
}

/// A block of declarations placed at a base in a model's variable list.
#[derive(Clone, Copy, Debug)]
pub struct Part {
    /// The block's declarations, in interface order.
    pub decls: &'static [Decl],
    /// Where the block's value references start.
    pub base: Base,
}

/// Everything a model declares: identity, default experiment, units and its placed blocks.
#[derive(Clone, Copy, Debug)]
pub struct ModelDecl {
    /// The model identifier: the binary's and the archive's name.
    pub model_identifier: &'static str,
    /// What the model is (the XML's `description`).
    pub description: &'static str,
    /// Default experiment: stop time (s).
    pub stop_time: f64,
    /// Default experiment: communication step (s).
    pub step_size: f64,
    /// Every unit the model's variables may name (with SI exponents for UnitDefinitions).
    pub units: &'static [super::vocabulary::UnitDef],
    /// In the order the variables appear in modelDescription.xml.
    pub parts: &'static [Part],
}

/// Handles to variables, typed by base type so a Real cannot be read as an Integer. They hold
/// the absolute value reference (block base + declared offset).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RealVar(pub u32);
/// The handle of an Integer or enumeration variable (see [`RealVar`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct IntVar(pub u32);
/// The handle of a Boolean variable (see [`RealVar`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BoolVar(pub u32);

/// A handle (or an array of handles) built from the value reference of its first element.
pub trait Handle: Sized {
    /// The value-reference space of the variables behind it.
    const BASE: BaseType;
    /// Number of scalar variables behind the handle.
    const LEN: u32;
    /// The handle whose first variable has value reference `vr`.
    fn from_vr(vr: u32) -> Self;
}

macro_rules! scalar_handle {
    ($($h:ident => $b:ident),*) => {$(
        impl Handle for $h {
            const BASE: BaseType = BaseType::$b;
            const LEN: u32 = 1;
            fn from_vr(vr: u32) -> Self {
                $h(vr)
            }
        }
    )*};
}
scalar_handle!(RealVar => Real, IntVar => Integer, BoolVar => Boolean);

impl<H: Handle, const N: usize> Handle for [H; N] {
    const BASE: BaseType = H::BASE;
    const LEN: u32 = N as u32 * H::LEN;
    fn from_vr(vr: u32) -> Self {
        std::array::from_fn(|i| H::from_vr(vr + i as u32 * H::LEN))
    }
}

/// The handle for `decls` placed at `base`. Panics (when a model is constructed, so every test
/// catches it) if the declarations do not match the handle: other base type, other length, or
/// value references that are not consecutive.
pub fn place<H: Handle>(decls: &[Decl], base: Base) -> H {
    let first = decls[0].vr;
    let mut next = first;
    for d in decls {
        assert!(
            d.var_type.base() == H::BASE && d.vr == next,
            "declaration {} does not fit its handle",
            d.name
        );
        next += d.shape.count();
    }
    assert_eq!(
        next - first,
        H::LEN,
        "declarations from {} do not fill their handle",
        decls[0].name
    );
    H::from_vr(base.of(H::BASE) + first)
}

/// Declares a block of variables once: a `Vars` struct of typed handles for the model code, a
/// `Decls` struct of the declarations (for defaults and validation in plain Rust), and the flat
/// declaration list `DECLS` for the interface. A field with several declarations (an array of
/// differently described elements) is written `name: [Handle; N] as [Decl; N] = [d1, d2, ...]`.
#[macro_export]
macro_rules! declare_block {
    (
        $(#[$m:meta])*
        pub struct $Vars:ident, $Decls:ident = $CONST:ident {
            $( $(#[$fm:meta])* $field:ident : $H:ty $(as $D:ty)? = [ $( $decl:expr ),+ $(,)? ] ),* $(,)?
        }
    ) => {
        $(#[$m])*
        #[derive(Clone, Copy, Debug)]
        pub struct $Vars {
            $(
                $(#[$fm])*
                #[doc = concat!("Handle of `", stringify!($field), "`, declared as `",
                    stringify!($($decl),+), "`.")]
                pub $field: $H
            ),*
        }

        /// The declarations behind each handle.
        #[derive(Clone, Copy, Debug)]
        pub struct $Decls {
            $(
                #[doc = concat!("The declaration behind `", stringify!($Vars), "::",
                    stringify!($field), "`.")]
                pub $field: $crate::declare_block!(@ty $($D)?)
            ),*
        }

        #[doc = concat!("The declarations of [`", stringify!($Vars), "`], for plain Rust.")]
        pub const $CONST: $Decls = $Decls {
            $( $field: $crate::declare_block!(@val [$($D)?] $($decl),+) ),*
        };

        impl $Vars {
            /// Every declaration of the block, in interface order.
            pub const DECLS: &'static [$crate::fmi::declaration::Decl] = &[ $( $( $decl ),+ ),* ];

            /// The handles of the block placed at `base`.
            pub fn at(base: $crate::fmi::declaration::Base) -> Self {
                let mut next = 0usize;
                $(
                    let n = [$( stringify!($decl) ),+].len();
                    let $field = $crate::fmi::declaration::place::<$H>(&Self::DECLS[next..next + n], base);
                    next += n;
                )*
                let _ = next;
                Self { $( $field ),* }
            }
        }
    };
    (@ty) => { $crate::fmi::declaration::Decl };
    (@ty $D:ty) => { $D };
    (@val [] $decl:expr) => { $decl };
    (@val [$D:ty] $($decl:expr),+) => { [ $( $decl ),+ ] };
}

/// Declares a model from blocks placed at explicit bases: the `ModelDecl` for the interface and
/// a struct of the placed handles for the model code, so each base is written once. The header
/// is `NAME(model identifier, units, default stop time, description)`.
#[macro_export]
macro_rules! declare_model {
    (
        $(#[$m:meta])*
        pub struct $Vars:ident = $CONST:ident($id:expr, $units:expr, $stop:expr, $desc:expr) {
            $( $field:ident : $Block:ty = at($r:expr, $i:expr, $b:expr) ),* $(,)?
        }
    ) => {
        #[doc = concat!("Everything [`", stringify!($Vars), "`]'s model declares, for its interface.")]
        pub const $CONST: $crate::fmi::declaration::ModelDecl = $crate::fmi::declaration::ModelDecl {
            model_identifier: $id,
            description: $desc,
            stop_time: $stop,
            step_size: 1e-3,
            units: $units,
            parts: &[ $( $crate::fmi::declaration::Part {
                decls: <$Block>::DECLS,
                base: $crate::fmi::declaration::Base::new($r, $i, $b),
            } ),* ],
        };

        $(#[$m])*
        #[derive(Clone, Copy, Debug)]
        pub struct $Vars {
            $(
                #[doc = concat!("The block `", stringify!($Block), "` placed at bases (",
                    stringify!($r, $i, $b), ").")]
                pub $field: $Block
            ),*
        }

        impl $Vars {
            /// Every block's handles at the bases written in the declaration.
            pub fn new() -> Self {
                Self { $( $field: <$Block>::at($crate::fmi::declaration::Base::new($r, $i, $b)) ),* }
            }
        }

        impl Default for $Vars {
            fn default() -> Self {
                Self::new()
            }
        }
    };
}
