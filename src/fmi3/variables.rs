//! The FMI 3.0 view of an interface: the scalar families `name[i]` and `name[j,i]` of the
//! declarations become one array variable each (with `Dimension`s, row-major, as FMI 3.0
//! serializes arrays), everything else stays a scalar. Built once per instance, so a get/set
//! looks a value reference up in a table indexed by it (one load: a binary search was a third of
//! a controller sample's cost) and expands it to the engine's consecutive scalar value
//! references without allocating.

use super::value_references::fmi3_vr;
use crate::fmi::interface::{Interface, Variable};
use crate::fmi::vocabulary::{BaseType, Causality, Initial, VarType, Variability};

/// One FMI 3.0 variable: a scalar, or an array over consecutive scalars of the interface.
#[derive(Clone, Debug, PartialEq)]
pub struct Fmi3Variable {
    /// `x`, `K`, `der(x)`, or the scalar's own name.
    pub name: String,
    /// The FMI 3.0 value reference (that of the first element).
    pub value_reference: u32,
    /// The engine's base type of the elements.
    pub base: BaseType,
    /// An Enumeration (an Integer of the engine with a declared type).
    pub enumeration: bool,
    /// Empty for a scalar; `[4]` for a vector, `[3, 4]` for a matrix.
    pub dims: Vec<u32>,
    /// Indices into `Interface::variables` of the elements, in row-major order.
    pub elements: Vec<usize>,
    /// The engine's (FMI 2.0) value reference of the first element; the others follow it.
    pub first: u32,
    /// Causality of every element.
    pub causality: Causality,
    /// Variability of every element.
    pub variability: Variability,
    /// Initial of every element.
    pub initial: Option<Initial>,
}

impl Fmi3Variable {
    /// Number of values a get/set of this variable moves.
    pub fn count(&self) -> usize {
        self.elements.len()
    }

    /// The first element's declaration (type, range, start of the whole array).
    pub fn head<'a>(&self, iface: &'a Interface) -> &'a Variable {
        &iface.variables[self.elements[0]]
    }
}

/// `stem[1,2]` → ("stem", [1, 2]); `der(x[3])` → ("der(x)", [3]); None for a plain name.
fn split_index(name: &str) -> Option<(String, Vec<u32>)> {
    if let Some(inner) = name.strip_prefix("der(").and_then(|s| s.strip_suffix(')')) {
        let (stem, idx) = split_index(inner)?;
        return Some((format!("der({stem})"), idx));
    }
    let open = name.find('[')?;
    let inner = name[open + 1..].strip_suffix(']')?;
    let idx = inner
        .split(',')
        .map(|s| s.parse::<u32>().ok().filter(|&i| i >= 1))
        .collect::<Option<Vec<_>>>()?;
    Some((name[..open].to_string(), idx))
}

/// Whether `b` may share an FMI 3.0 array with `a` (one element declares the whole array's
/// type, causality, variability, initial and range).
fn same_kind(a: &Variable, b: &Variable) -> bool {
    a.var_type == b.var_type
        && a.causality == b.causality
        && a.variability == b.variability
        && a.initial == b.initial
        && a.min == b.min
        && a.max == b.max
}

/// The dimensions of a complete row-major family with these 1-based indices, or None.
fn dims_of(indices: &[Vec<u32>]) -> Option<Vec<u32>> {
    let rank = indices.first()?.len();
    if indices.iter().any(|i| i.len() != rank) {
        return None;
    }
    let dims: Vec<u32> = (0..rank)
        .map(|k| indices.iter().map(|i| i[k]).max().unwrap_or(0))
        .collect();
    let mut expected = vec![1u32; rank];
    for idx in indices {
        if *idx != expected {
            return None;
        }
        // Next row-major index.
        for k in (0..rank).rev() {
            if expected[k] < dims[k] {
                expected[k] += 1;
                break;
            }
            expected[k] = 1;
        }
    }
    let total: u32 = dims.iter().product();
    (total as usize == indices.len()).then_some(dims)
}

/// The FMI 3.0 variables of an interface, with a lookup table by value reference.
#[derive(Clone, Debug)]
pub struct Fmi3Variables {
    vars: Vec<Fmi3Variable>,
    /// By FMI 3.0 value reference: 1 + the index into `vars`, or 0 for no variable.
    by_vr: Vec<u32>,
    /// The largest number of values one get/set of distinct variables can move.
    pub scalars: usize,
}

impl Fmi3Variables {
    /// The FMI 3.0 view of `iface`.
    pub fn new(iface: &Interface) -> Self {
        let mut vars: Vec<Fmi3Variable> = Vec::new();
        let vs = &iface.variables;
        let mut i = 0;
        while i < vs.len() {
            let mut end = i + 1;
            let family = split_index(&vs[i].name);
            if let Some((stem, _)) = &family {
                while end < vs.len()
                    && split_index(&vs[end].name).is_some_and(|(s, _)| s == *stem)
                    && same_kind(&vs[i], &vs[end])
                    && vs[end].value_reference == vs[i].value_reference + (end - i) as u32
                {
                    end += 1;
                }
            }
            let dims = family.as_ref().and_then(|_| {
                let idx: Vec<Vec<u32>> = (i..end)
                    .filter_map(|k| split_index(&vs[k].name).map(|(_, idx)| idx))
                    .collect();
                dims_of(&idx)
            });
            let (name, dims, range) = match (family, dims) {
                (Some((stem, _)), Some(dims)) => (stem, dims, i..end),
                _ => (vs[i].name.clone(), Vec::new(), i..i + 1),
            };
            let head = &vs[range.start];
            vars.push(Fmi3Variable {
                name,
                value_reference: fmi3_vr(head),
                base: head.var_type.base(),
                enumeration: matches!(head.var_type, VarType::Enumeration(_)),
                dims,
                first: head.value_reference,
                causality: head.causality,
                variability: head.variability,
                initial: head.initial,
                elements: range.clone().collect(),
            });
            i = range.end;
        }
        let len = vars.iter().map(|v| v.value_reference as usize + 1).max();
        let mut by_vr = vec![0u32; len.unwrap_or(0)];
        for (k, v) in vars.iter().enumerate() {
            by_vr[v.value_reference as usize] = k as u32 + 1;
        }
        let scalars = vars.iter().map(Fmi3Variable::count).sum();
        Fmi3Variables {
            vars,
            by_vr,
            scalars,
        }
    }

    /// In interface order (the order of modelDescription.xml).
    pub fn iter(&self) -> impl Iterator<Item = &Fmi3Variable> {
        self.vars.iter()
    }

    /// The variable with this FMI 3.0 value reference.
    pub fn find(&self, vr: u32) -> Option<&Fmi3Variable> {
        let k = *self.by_vr.get(vr as usize)?;
        k.checked_sub(1).map(|k| &self.vars[k as usize])
    }

    /// The FMI 3.0 variable one of whose elements is the interface variable `name`.
    pub fn containing(&self, iface: &Interface, name: &str) -> Option<&Fmi3Variable> {
        self.vars
            .iter()
            .find(|v| v.elements.iter().any(|&e| iface.variables[e].name == name))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn indices_parse() {
        assert_eq!(split_index("x[2]"), Some(("x".into(), vec![2])));
        assert_eq!(split_index("K[3,4]"), Some(("K".into(), vec![3, 4])));
        assert_eq!(split_index("der(x[1])"), Some(("der(x)".into(), vec![1])));
        assert_eq!(split_index("u"), None);
        assert_eq!(split_index("x[0]"), None);
        assert_eq!(split_index("x[a]"), None);
    }

    #[test]
    fn only_complete_row_major_families_are_arrays() {
        let v = |a: &[u32]| a.to_vec();
        assert_eq!(dims_of(&[v(&[1]), v(&[2]), v(&[3])]), Some(vec![3]));
        assert_eq!(
            dims_of(&[v(&[1, 1]), v(&[1, 2]), v(&[2, 1]), v(&[2, 2])]),
            Some(vec![2, 2])
        );
        assert_eq!(dims_of(&[v(&[1]), v(&[3])]), None);
        assert_eq!(dims_of(&[v(&[2]), v(&[1])]), None);
        assert_eq!(dims_of(&[v(&[1, 1]), v(&[1, 2]), v(&[2, 2])]), None);
        assert_eq!(dims_of(&[v(&[1]), v(&[1, 2])]), None);
    }
}
