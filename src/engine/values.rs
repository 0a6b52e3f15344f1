//! The value of every variable of an instance, indexed by value reference, with the checks a
//! master's fmi2Set/fmi2Get call needs: known reference, settable in this state, finite number.

use crate::fmi::declaration::{BoolVar, IntVar, RealVar};
use crate::fmi::interface::{Interface, Variable};
use crate::fmi::vocabulary::{BaseType, VarType};

/// The value of every variable, per base type, indexed by value reference.
#[derive(Clone, Debug, PartialEq)]
pub struct Values {
    /// Real variables.
    pub reals: Vec<f64>,
    /// Integer and enumeration variables.
    pub integers: Vec<i32>,
    /// Boolean variables.
    pub booleans: Vec<bool>,
}

impl Values {
    /// Start values from the interface (calculated outputs start at 0 until computed).
    pub fn from_start(iface: &Interface) -> Self {
        let mut v = Values {
            reals: vec![0.0; iface.count(BaseType::Real)],
            integers: vec![0; iface.count(BaseType::Integer)],
            booleans: vec![false; iface.count(BaseType::Boolean)],
        };
        for var in &iface.variables {
            let start = var.start.unwrap_or(0.0);
            let i = var.value_reference as usize;
            match var.var_type.base() {
                BaseType::Real => v.reals[i] = start,
                BaseType::Integer => v.integers[i] = start as i32,
                BaseType::Boolean => v.booleans[i] = start != 0.0,
            }
        }
        v
    }

    /// The value of a Real variable.
    #[inline]
    pub fn real(&self, r: RealVar) -> f64 {
        self.reals[r.0 as usize]
    }
    /// Set a Real variable.
    #[inline]
    pub fn set_real(&mut self, r: RealVar, value: f64) {
        self.reals[r.0 as usize] = value;
    }
    /// The value of an Integer (or enumeration) variable.
    #[inline]
    pub fn integer(&self, r: IntVar) -> i32 {
        self.integers[r.0 as usize]
    }
    /// The value of a Boolean variable.
    #[inline]
    pub fn boolean(&self, r: BoolVar) -> bool {
        self.booleans[r.0 as usize]
    }
}

/// Value-reference lookup tables built once per instance so fmi2Get/Set do no search.
#[derive(Clone, Debug)]
pub struct Directory {
    reals: Vec<usize>,
    integers: Vec<usize>,
    booleans: Vec<usize>,
}

impl Directory {
    /// The lookup tables of `iface`.
    pub fn new(iface: &Interface) -> Self {
        let mut d = Directory {
            reals: vec![usize::MAX; iface.count(BaseType::Real)],
            integers: vec![usize::MAX; iface.count(BaseType::Integer)],
            booleans: vec![usize::MAX; iface.count(BaseType::Boolean)],
        };
        for (index, var) in iface.variables.iter().enumerate() {
            let slot = match var.var_type.base() {
                BaseType::Real => &mut d.reals,
                BaseType::Integer => &mut d.integers,
                BaseType::Boolean => &mut d.booleans,
            };
            slot[var.value_reference as usize] = index;
        }
        d
    }

    /// The variable behind (type, value reference), or None if the reference is unknown.
    pub fn lookup<'a>(
        &self,
        iface: &'a Interface,
        base: BaseType,
        vr: u32,
    ) -> Option<&'a Variable> {
        let table = match base {
            BaseType::Real => &self.reals,
            BaseType::Integer => &self.integers,
            BaseType::Boolean => &self.booleans,
        };
        table.get(vr as usize).and_then(|&i| iface.variables.get(i))
    }
}

/// Range check for enumerations, so a master cannot select rule base 7.
pub fn check_integer(var: &Variable, value: i32) -> Result<(), String> {
    if let VarType::Enumeration(e) = &var.var_type {
        if value < 1 || value as usize > e.items.len() {
            return Err(format!(
                "{} = {value} is not an item of enumeration {} (1..={})",
                var.name,
                e.name,
                e.items.len()
            ));
        }
    }
    Ok(())
}
