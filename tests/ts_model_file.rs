//! The model-file checker in Rust (`control::ts_model`, what `cargo fmu --ts-model` reads) and
//! in Python (`scripts/ts-model check`, python/ts_model.py) accept and refuse the same files,
//! naming the same key with the same message: each file below goes through both.

use std::path::PathBuf;
use std::process::Command;
use tsfuzzy_fmu::control::ts_model::parse;

/// A model file both checkers accept (shared with the unit tests of `control::ts_model`).
const GOOD: &str = include_str!("data/ts_model_good.toml");

/// (edit of GOOD: replace `from` by `to`, and what to expect: None = accepted, Some(key)).
const CASES: &[(&str, &str, Option<&str>)] = &[
    ("", "", None),
    ("order = 2", "order = 2\npremise_range = [-5.0, 3.0]", None),
    ("a = [-9.8, -0.1]", "a = [1.0, 2.0, 3.0]", Some("rule[1].a")),
    ("a = [9.8, -0.1]", "a = [1.0, nan]", Some("rule[2].a[2]")),
    ("a = [9.8, -0.1]", "a = [1.0, \"x\"]", Some("rule[2].a[2]")),
    ("a = [9.8, -0.1]", "a = 3", Some("rule[2].a")),
    (
        "b = 4.0\nmembership = { type = \"g",
        "b = 0.0\nmembership = { type = \"g",
        Some("rule[2].b"),
    ),
    (
        "b = 4.0\nmembership = { type = \"t",
        "b = -4.0\nmembership = { type = \"t",
        Some("rule[1].b"),
    ),
    (
        "b = 4.0\nmembership = { type = \"t",
        "b = inf\nmembership = { type = \"t",
        Some("rule[1].b"),
    ),
    (
        "b = 4.0\nmembership = { type = \"t",
        "b = 4.0\ngain = 1\nmembership = { type = \"t",
        Some("rule[1].gain"),
    ),
    (
        "b = 4.0\nmembership = { type = \"t",
        "b = 4.0\npoint = nan\nmembership = { type = \"t",
        Some("rule[1].point"),
    ),
    ("order = 2", "order = 9", Some("order")),
    ("order = 2", "order = 2.0", Some("order")),
    ("order = 2", "order = 0", Some("order")),
    ("name = \"Pendulum\"", "name = \"my model\"", Some("name")),
    ("name = \"Pendulum\"", "name = \"1st\"", Some("name")),
    ("name = \"Pendulum\"", "name = 3", Some("name")),
    ("premise = \"q\"", "premise = \"\"", Some("premise")),
    (
        "period = 1e-3",
        "period = 1e-3\nperiode = 1e-3",
        Some("periode"),
    ),
    ("period = 1e-3", "", Some("period")),
    ("period = 1e-3", "period = 0.0", Some("period")),
    ("period = 1e-3", "period = -1", Some("period")),
    ("u_max = 2.0", "u_max = -1.0", Some("u_max")),
    (
        "u_max = 2.0",
        "u_max = 2.0\nestimator_input_gain = 6.0",
        None,
    ),
    (
        "u_max = 2.0",
        "u_max = 2.0\nestimator_input_gain = 0",
        Some("estimator_input_gain"),
    ),
    (
        "u_max = 2.0",
        "u_max = 2.0\nestimator_input_gain = \"big\"",
        Some("estimator_input_gain"),
    ),
    (
        "estimator_bandwidth = 100.0",
        "estimator_bandwidth = \"fast\"",
        Some("estimator_bandwidth"),
    ),
    (
        "pattern = \"binomial\"",
        "pattern = \"paper\"",
        Some("reference.pattern"),
    ),
    (
        "pattern = \"binomial\"",
        "pattern = \"bessel\"",
        Some("reference.pattern"),
    ),
    ("pattern = \"binomial\"", "", Some("reference.pattern")),
    ("pattern = \"binomial\"", "pattern = \"butterworth\"", None),
    ("omega0 = 20.0", "omega0 = inf", Some("reference.omega0")),
    ("omega0 = 20.0", "", Some("reference.omega0")),
    (
        "omega0 = 20.0",
        "omega0 = 20.0\nzeta = 1",
        Some("reference.zeta"),
    ),
    ("sigma = 0.1", "sigma = -0.1", Some("adaptation.sigma")),
    ("sigma = 0.1", "sigma = 0", None),
    ("gamma_bar = 10.0", "", Some("adaptation.gamma_bar")),
    (
        "[adaptation]\ngamma_bar = 10.0\nsigma = 0.1\n",
        "",
        Some("adaptation"),
    ),
    (
        "[reference]\nomega0 = 20.0\npattern = \"binomial\"\n",
        "",
        Some("reference"),
    ),
    (
        "type = \"trapezoidal\"",
        "type = \"bell\"",
        Some("rule[1].membership.type"),
    ),
    (
        "parameters = [2.0, 0.8]",
        "parameters = [2.0, 0.0]",
        Some("rule[2].membership.parameters"),
    ),
    (
        "parameters = [2.0, 0.8]",
        "parameters = [2.0, 0.8, 1.0]",
        Some("rule[2].membership.parameters"),
    ),
    (
        "parameters = [2.0, 0.8]",
        "parameters = [2.0, nan]",
        Some("rule[2].membership.parameters"),
    ),
    (
        "parameters = [-inf, -inf, -1.0, 1.0]",
        "parameters = [-inf, -2.0, -1.0, 1.0]",
        None,
    ),
    (
        "parameters = [-inf, -inf, -1.0, 1.0]",
        "parameters = [-inf, -inf, inf, inf]",
        Some("rule[1].membership.parameters"),
    ),
    (
        "parameters = [-inf, -inf, -1.0, 1.0]",
        "parameters = [-3.0, -2.0, -4.0, 1.0]",
        Some("rule[1].membership.parameters"),
    ),
    (
        "{ type = \"gaussian\", parameters = [2.0, 0.8] }",
        "{ type = \"gaussian\", parameters = [2.0, 0.8], width = 1 }",
        Some("rule[2].membership.width"),
    ),
    // a gap: the trapezoid ends at 1, a triangle starts at 1.5
    (
        "{ type = \"gaussian\", parameters = [2.0, 0.8] }",
        "{ type = \"triangular\", parameters = [1.5, 2.0, 3.0] }",
        Some("rule"),
    ),
    (
        "{ type = \"gaussian\", parameters = [2.0, 0.8] }",
        "{ type = \"triangular\", parameters = [1.0, 2.0, 3.0] }",
        Some("rule"),
    ),
    (
        "{ type = \"gaussian\", parameters = [2.0, 0.8] }",
        "{ type = \"triangular\", parameters = [0.5, 2.0, inf] }",
        None,
    ),
    (
        "{ type = \"gaussian\", parameters = [2.0, 0.8] }",
        "{ type = \"triangular\", parameters = [2.0, 2.0, 2.0] }",
        Some("rule[2].membership.parameters"),
    ),
    // covered on (-inf, 3], not on premise_range [-5, 4]
    (
        "order = 2",
        "order = 2\npremise_range = [-5.0, 4.0]\n",
        None,
    ),
    (
        "order = 2",
        "order = 2\npremise_range = [3.0, -5.0]",
        Some("premise_range"),
    ),
    (
        "order = 2",
        "order = 2\npremise_range = [0, inf]",
        Some("premise_range"),
    ),
    (
        "{ type = \"gaussian\", parameters = [2.0, 0.8] }",
        "{ type = \"sector\", parameters = [2.85], function = \"sin\", side = \"lower\" }",
        None,
    ),
    (
        "{ type = \"gaussian\", parameters = [2.0, 0.8] }",
        "{ type = \"sector\", parameters = [3.2], function = \"sin\", side = \"lower\" }",
        Some("rule[2].membership.parameters"),
    ),
    (
        "{ type = \"gaussian\", parameters = [2.0, 0.8] }",
        "{ type = \"sector\", parameters = [2.0], function = \"cos\", side = \"lower\" }",
        Some("rule[2].membership.function"),
    ),
    (
        "{ type = \"gaussian\", parameters = [2.0, 0.8] }",
        "{ type = \"sector\", parameters = [2.0], function = \"sin\" }",
        Some("rule[2].membership.side"),
    ),
    (
        "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
        "",
        Some("rule[2].membership"),
    ),
    (
        "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
        "membership = 1",
        Some("rule[2].membership"),
    ),
    // [measurements] (order 2: only the first derivative can be measured)
    (
        "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
        concat!(
            "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
            "\n\n[measurements]\ny_noise = 1e-4\nderivatives = [{ order = 1, noise = 0.01 }]\n"
        ),
        None,
    ),
    (
        "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
        concat!(
            "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
            "\n\n[measurements]\ny_noise = 1e-4\nderivatives = [{ order = 1, noise = 0 }]\n"
        ),
        None,
    ),
    (
        "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
        concat!(
            "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
            "\n\n[measurements]\ny_noise = 1e-4\n"
        ),
        None,
    ),
    (
        "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
        concat!(
            "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
            "\n\n[measurements]\nderivatives = []\n"
        ),
        None,
    ),
    (
        "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
        concat!(
            "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
            "\n\n[measurements]\ny_noise = 1e-4\nderivatives = [{ order = 2, noise = 0.01 }]\n"
        ),
        Some("measurements.derivatives[1].order"),
    ),
    (
        "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
        concat!(
            "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
            "\n\n[measurements]\ny_noise = 1e-4\nderivatives = [{ order = 0, noise = 0.01 }]\n"
        ),
        Some("measurements.derivatives[1].order"),
    ),
    (
        "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
        concat!(
            "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
            "\n\n[measurements]\ny_noise = 1e-4\nderivatives = [{ order = 1.0, noise = 0.01 }]\n"
        ),
        Some("measurements.derivatives[1].order"),
    ),
    (
        "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
        concat!(
            "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
            "\n\n[measurements]\ny_noise = 1e-4\nderivatives = [{ order = true, noise = 0.01 }]\n"
        ),
        Some("measurements.derivatives[1].order"),
    ),
    (
        "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
        concat!(
            "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
            "\n\n[measurements]\ny_noise = 1e-4\nderivatives = [{ order = 1, noise = -0.1 }]\n"
        ),
        Some("measurements.derivatives[1].noise"),
    ),
    (
        "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
        concat!(
            "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
            "\n\n[measurements]\ny_noise = 1e-4\nderivatives = [{ order = 1, noise = inf }]\n"
        ),
        Some("measurements.derivatives[1].noise"),
    ),
    (
        "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
        concat!(
            "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
            "\n\n[measurements]\ny_noise = 1e-4\nderivatives = [{ order = 1, noise = 0.1 }, { order = 1, noise = 0.2 }]\n"
        ),
        Some("measurements.derivatives[2].order"),
    ),
    (
        "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
        concat!(
            "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
            "\n\n[measurements]\nderivatives = [{ order = 1, noise = 0.01 }]\n"
        ),
        Some("measurements.y_noise"),
    ),
    (
        "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
        concat!(
            "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
            "\n\n[measurements]\ny_noise = 0\nderivatives = [{ order = 1, noise = 0.01 }]\n"
        ),
        Some("measurements.y_noise"),
    ),
    (
        "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
        concat!(
            "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
            "\n\n[measurements]\ny_noise = 1e-4\ntachometer = 1\n"
        ),
        Some("measurements.tachometer"),
    ),
    (
        "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
        concat!(
            "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
            "\n\n[measurements]\ny_noise = 1e-4\nderivatives = [{ order = 1, noise = 0.1, unit = \"rad/s\" }]\n"
        ),
        Some("measurements.derivatives[1].unit"),
    ),
    (
        "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
        concat!(
            "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
            "\n\n[measurements]\ny_noise = 1e-4\nderivatives = [{ order = 1 }]\n"
        ),
        Some("measurements.derivatives[1].noise"),
    ),
    (
        "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
        concat!(
            "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
            "\n\n[measurements]\ny_noise = 1e-4\nderivatives = 3\n"
        ),
        Some("measurements.derivatives"),
    ),
    (
        "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
        concat!(
            "membership = { type = \"gaussian\", parameters = [2.0, 0.8] }",
            "\n\n[measurements]\ny_noise = 1e-4\nderivatives = [1]\n"
        ),
        Some("measurements.derivatives[1]"),
    ),
    (
        "u_max = 2.0",
        "u_max = 2.0\nmeasurements = 3",
        Some("measurements"),
    ),
    // the identification of the input gain ([adaptation] input_gain_*)
    (
        "sigma = 0.1",
        "sigma = 0.1\ninput_gain_range = [0.3, 1.5]\ninput_gain_band = [5.0, 20.0]\ninput_gain_memory = 0.5",
        None,
    ),
    (
        "sigma = 0.1",
        "sigma = 0.1\ninput_gain_range = [0.3, 0.9]\ninput_gain_band = [5.0, 20.0]\ninput_gain_memory = 0.5",
        Some("adaptation.input_gain_range"),
    ),
    (
        "sigma = 0.1",
        "sigma = 0.1\ninput_gain_range = [0.0, 1.5]\ninput_gain_band = [5.0, 20.0]\ninput_gain_memory = 0.5",
        Some("adaptation.input_gain_range"),
    ),
    (
        "sigma = 0.1",
        "sigma = 0.1\ninput_gain_range = 2\ninput_gain_band = [5.0, 20.0]\ninput_gain_memory = 0.5",
        Some("adaptation.input_gain_range"),
    ),
    (
        "sigma = 0.1",
        "sigma = 0.1\ninput_gain_range = [0.3, 1.5]\ninput_gain_band = [20.0, 5.0]\ninput_gain_memory = 0.5",
        Some("adaptation.input_gain_band"),
    ),
    (
        "sigma = 0.1",
        "sigma = 0.1\ninput_gain_range = [0.3, 1.5]\ninput_gain_band = [5.0, inf]\ninput_gain_memory = 0.5",
        Some("adaptation.input_gain_band"),
    ),
    (
        "sigma = 0.1",
        "sigma = 0.1\ninput_gain_range = [0.3, 1.5]\ninput_gain_memory = 0.5",
        Some("adaptation.input_gain_band"),
    ),
    (
        "sigma = 0.1",
        "sigma = 0.1\ninput_gain_range = [0.3, 1.5]\ninput_gain_band = [5.0, 20.0]",
        Some("adaptation.input_gain_memory"),
    ),
    (
        "sigma = 0.1",
        "sigma = 0.1\ninput_gain_range = [0.3, 1.5]\ninput_gain_band = [5.0, 20.0]\ninput_gain_memory = 0",
        Some("adaptation.input_gain_memory"),
    ),
    (
        "sigma = 0.1",
        "sigma = 0.1\ninput_gain_band = [5.0, 20.0]",
        Some("adaptation.input_gain_range"),
    ),
    ("[source]", "[source]", None),
    ("order = 2", "order = [", Some("(file)")),
];

fn python() -> String {
    std::env::var("PYTHON").unwrap_or_else(|_| "python3".into())
}

#[test]
fn the_rust_and_python_checkers_agree_on_every_file() {
    let repo = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let usable = Command::new(python())
        .args(["-c", "import numpy, tomllib"])
        .status()
        .is_ok_and(|s| s.success());
    if !usable && std::env::var_os("TS_MODEL_REQUIRE_PYTHON").is_none() {
        // scripts/test runs with the venv's python3 (numpy, Python >= 3.11), so CI runs it
        eprintln!(
            "SKIPPED: {} has no numpy/tomllib (source scripts/venv.sh)",
            python()
        );
        return;
    }
    let dir = std::env::temp_dir().join(format!("ts_model_file_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut files = Vec::new();
    for (i, (from, to, want)) in CASES.iter().enumerate() {
        let text = if from.is_empty() {
            GOOD.to_string()
        } else if *from == "[source]" {
            format!("{GOOD}\n[source]\nfmu = \"P.fmu\"\noutput = \"q\"\n")
        } else {
            assert!(GOOD.contains(from), "case {i}: {from:?} not in the file");
            GOOD.replacen(from, to, 1)
        };
        let path = dir.join(format!("case{i}.toml"));
        std::fs::write(&path, &text).unwrap();
        files.push((path, text, *want));
    }
    for example in [
        "flexible_joint_lfm",
        "pendulum",
        "motor_pendulum",
        "motor_pendulum_tachometer",
    ] {
        let path = repo.join(format!("examples/ts/{example}.toml"));
        let text = std::fs::read_to_string(&path).unwrap();
        files.push((path, text, None));
    }
    // One interpreter for all files: `check` of python/ts_model.py on each, one line per file.
    let script = r#"
import sys
sys.path.insert(0, sys.argv[1])
import ts_model
for f in sys.argv[2:]:
    try:
        ts_model.check(f)
        print("ok")
    except ts_model.ModelFileError as e:
        print("error " + str(e).replace(chr(10), " "))
"#;
    let out = Command::new(python())
        .arg("-c")
        .arg(script)
        .arg(repo.join("python"))
        .args(files.iter().map(|f| &f.0))
        .output()
        .expect("python3 (with numpy) runs python/ts_model.py");
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(
        out.status.success(),
        "python: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), files.len(), "{stdout}");
    for ((path, text, want), py) in files.iter().zip(lines) {
        let rust = parse(text, true);
        match (&rust, want) {
            (Ok(_), None) => assert_eq!(py, "ok", "{}: Python refuses", path.display()),
            (Err(e), Some(key)) => {
                assert_eq!(&e.key, key, "{}: Rust names {e}", path.display());
                let py = py.strip_prefix("error ").unwrap_or(py);
                if e.key == "(file)" {
                    assert!(py.starts_with("(file): not TOML"), "{py}");
                } else {
                    assert_eq!(e.to_string(), py, "{}: the messages differ", path.display());
                }
            }
            (r, w) => panic!("{}: Rust {r:?}, expected {w:?}", path.display()),
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
