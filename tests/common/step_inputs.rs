//! Inputs of the allocation tests (tests/no_alloc.rs, tests/fmi3_no_alloc.rs), by FMI 2.0 name.

/// Inputs that stay physically meaningful for every model: a controller tracking a slow sine
/// (measured link slightly off the reference), a plant torque of a few tenths of N·m.
pub fn input_value(name: &str, t: f64) -> f64 {
    let (s, c) = t.sin_cos();
    match name {
        "x[1]" => 0.5 * s + 0.01,
        "x[2]" => 0.5 * c,
        "x[3]" => 0.51 * s,
        "x[4]" => 0.51 * c,
        "qd" => 0.5 * s,
        "qd_d1" => 0.5 * c,
        "qd_d2" => -0.5 * s,
        "qd_d3" => -0.5 * c,
        "qd_d4" => 0.5 * s,
        "u" => 0.3 * s,
        _ => 0.0,
    }
}
