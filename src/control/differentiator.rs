//! Link-side coordinates z = [q1, q̇1, q̈1, q⃛1] from measurements only: q1 and q̇1 are measured,
//! q̈1 and q⃛1 are backward differences of the sampled link velocity. Computing them from the
//! nominal model instead would feed the model error back into the adaptation (docs/formulation.md §4).

/// z at the current sample from x = [q1, q̇1, q2, q̇2], the previous velocity and acceleration
/// estimate, and the sample period h > 0. `z[2]` is the acceleration to remember for the next call.
#[inline]
pub fn link_coordinates(x: &[f64; 4], x2_prev: f64, z3_prev: f64, h: f64) -> [f64; 4] {
    let z3 = (x[1] - x2_prev) / h;
    let z4 = (z3 - z3_prev) / h;
    [x[0], x[1], z3, z4]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn differences_of_a_cubic_velocity() {
        // q̇ = t³: backward differences give the exact derivatives at shifted points.
        let h = 1e-2;
        let v = |t: f64| t * t * t;
        let t = 1.0;
        let z3_prev = (v(t - h) - v(t - 2.0 * h)) / h;
        let z = link_coordinates(&[0.3, v(t), 0.0, 0.0], v(t - h), z3_prev, h);
        assert!((z[2] - 3.0 * (t - h / 2.0).powi(2) - h * h / 4.0).abs() < 1e-9);
        // Second backward difference of t³ is 6(t − h).
        assert!((z[3] - 6.0 * (t - h)).abs() < 1e-7);
        assert_eq!(z[0], 0.3);
    }
}
