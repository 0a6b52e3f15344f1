//! Prints examples/ts/flexible_joint_lfm.toml: the TS model file of TsFuzzyMrac's LFM rule base
//! with its default design (ESO estimator), the rule rows exactly as the controller computes
//! them (`controller::rule_row` of the nominal arm, printed with full precision), so the
//! generated controller reproduces TsFuzzyMrac bit for bit (tests/python/test_ts_generated.py).
//!
//! `cargo run --example ts_lfm_rows > examples/ts/flexible_joint_lfm.toml`

use tsfuzzy_fmu::control::controller::rule_row;
use tsfuzzy_fmu::control::ControllerConfig;

fn main() {
    let c = ControllerConfig::default();
    let n = &c.nominal;
    let ki = n.stiffness / n.link_inertia;
    let kj = n.stiffness / n.rotor_inertia;
    let b = n.input_gain();
    let pi = std::f64::consts::PI;
    println!(
        "# TsFuzzyMrac's LFM rule base (docs/formulation.md D7) with its default design and the"
    );
    println!("# ESO estimator (estimator = 1, the link encoder only): the rows are the controller's own,");
    println!(
        "# printed by `cargo run --example ts_lfm_rows` (nominal arm, khat = {:?}).",
        n.stiffness
    );
    println!(
        "# The generated controller reproduces TsFuzzyMrac with fuzzyModel = 2, estimator = 1,"
    );
    println!(
        "# startupTime = 0 bit for bit (tests/python/test_ts_generated.py); estimator_input_gain"
    );
    println!(
        "# is its ESO's b0 = esoStiffness/(Ihat Jhat), esoStiffness = {:?}.",
        c.eso_stiffness
    );
    println!("name = \"FlexibleJointLfm\"");
    println!("order = 4");
    println!("premise = \"x[1]\"");
    println!("u_max = {:?}", c.u_max);
    println!("period = {:?}", c.sample_period);
    println!("estimator_bandwidth = {:?}", c.eso_bandwidth);
    // b0 = esoStiffness/(Ihat Jhat), as the controller's ESO computes it
    println!(
        "estimator_input_gain = {:?}",
        c.eso_stiffness / (n.link_inertia * n.rotor_inertia)
    );
    println!();
    println!("[reference]");
    println!("omega0 = {:?}", c.omega0);
    println!("pattern = \"paper\"");
    println!();
    println!("[adaptation]");
    println!("gamma_bar = {:?}", c.gamma_bar);
    println!("sigma = {:?}", c.sigma);
    let points = [-pi, 0.0, pi];
    let slopes = [-1.0, 1.0, -1.0];
    for (j, (p, g)) in points.iter().zip(slopes).enumerate() {
        let a = rule_row(g * n.gravity_rate(), ki, kj);
        let left = if j == 0 {
            "-inf".to_string()
        } else {
            format!("{:?}", points[j - 1])
        };
        let right = if j == 2 {
            "inf".to_string()
        } else {
            format!("{:?}", points[j + 1])
        };
        println!();
        println!("[[rule]]");
        println!("a = [{:?}, {:?}, {:?}, {:?}]", a[0], a[1], a[2], a[3]);
        println!("b = {b:?}");
        println!("point = {p:?}");
        println!("membership = {{ type = \"triangular\", parameters = [{left}, {p:?}, {right}] }}");
    }
}
