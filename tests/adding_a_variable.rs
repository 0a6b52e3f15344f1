//! Adding a variable is one declaration plus the line that computes it. A test-only model,
//! `TsFuzzyMracPlus`, is TsFuzzyMrac with one more output, `uAbs` = |u|: the declaration is the
//! one line in `declare_block!` below, the computation the one line in `do_step`. The test
//! checks that the XML, the value-reference dispatch and the documentation all carry it, and
//! that no existing variable moved.

use std::ffi::CString;
use std::sync::Arc;
use tsfuzzy_fmu::engine::instance::Instance;
use tsfuzzy_fmu::engine::logger::Log;
use tsfuzzy_fmu::engine::model::{Model, ModelSpec, StepError};
use tsfuzzy_fmu::engine::values::Values;
use tsfuzzy_fmu::fmi::declaration::{Decl, RealVar};
use tsfuzzy_fmu::fmi::Interface;
use tsfuzzy_fmu::fmi2::logger::Fmi2Logger;
use tsfuzzy_fmu::fmi2::model_description;
use tsfuzzy_fmu::fmi2::types::Status;
use tsfuzzy_fmu::models::declarations::{
    ControllerInputVars, ControllerOutputVars, ControllerParameterVars, EstimatorOutputVars,
    EstimatorVars, FrictionIdVars, IdentificationOutputVars, InertiaIdVars, RobustVars,
    SamplePeriodVars, StandstillVars, TS_FUZZY_MRAC, UNITS,
};
use tsfuzzy_fmu::models::documentation;
use tsfuzzy_fmu::models::ts_fuzzy_mrac::TsFuzzyMracModel;
use tsfuzzy_fmu::{declare_block, declare_model};

#[path = "common/linked.rs"]
mod linked;

declare_block! {
    /// The variables only TsFuzzyMracPlus has.
    pub struct PlusVars, PlusDecls = PLUS {
        u_abs: RealVar = [Decl::output("uAbs", 0).unit("N.m").doc("magnitude of the torque u")],
    }
}

declare_model! {
    pub struct TsFuzzyMracPlusVars = TS_FUZZY_MRAC_PLUS("TsFuzzyMracPlus", UNITS, 10.0,
        "TsFuzzyMrac with one more output (test-only)") {
        inp: ControllerInputVars = at(0, 0, 0),
        out: ControllerOutputVars = at(9, 0, 0),
        par: ControllerParameterVars = at(31, 0, 0),
        estimator: EstimatorVars = at(46, 1, 3),
        estimate: EstimatorOutputVars = at(48, 0, 0),
        sampling: SamplePeriodVars = at(53, 0, 0),
        robust: RobustVars = at(54, 0, 4),
        identified: IdentificationOutputVars = at(62, 0, 0),
        inertias: InertiaIdVars = at(63, 0, 6),
        friction_id: FrictionIdVars = at(69, 0, 7),
        standstill: StandstillVars = at(72, 0, 0),
        plus: PlusVars = at(74, 0, 0),
    }
}

#[derive(Clone, Default)]
struct TsFuzzyMracPlus {
    inner: TsFuzzyMracModel,
    vars: TsFuzzyMracPlusVars,
}

impl Model for TsFuzzyMracPlus {
    fn initialize(&mut self, v: &mut Values, t0: f64) -> Result<(), String> {
        self.inner.initialize(v, t0)
    }
    fn do_step(&mut self, v: &mut Values, t: f64, h: f64) -> Result<(), StepError> {
        self.inner.do_step(v, t, h)?;
        v.set_real(self.vars.plus.u_abs, v.real(self.vars.out.u).abs());
        Ok(())
    }
    fn internal_len(&self) -> usize {
        self.inner.internal_len()
    }
    fn save_internal(&self, out: &mut [f64]) {
        self.inner.save_internal(out)
    }
    fn restore_internal(
        &mut self,
        v: &mut Values,
        i: bool,
        t0: f64,
        b: &[f64],
    ) -> Result<(), String> {
        self.inner.restore_internal(v, i, t0, b)
    }
    fn box_clone(&self) -> Box<dyn Model> {
        Box::new(self.clone())
    }
}

fn interface() -> &'static Interface {
    static I: std::sync::OnceLock<Interface> = std::sync::OnceLock::new();
    I.get_or_init(|| Interface::new(&TS_FUZZY_MRAC_PLUS).expect("valid declarations"))
}

fn spec() -> &'static ModelSpec {
    let (_, guid) = model_description::generate(interface());
    Box::leak(Box::new(ModelSpec {
        model_identifier: "TsFuzzyMracPlus",
        guid: Box::leak(guid.into_boxed_str()),
        interface: &interface,
        create: &|| Box::new(TsFuzzyMracPlus::default()),
    }))
}

#[test]
fn the_new_output_is_in_the_xml_and_nothing_moved() {
    let (xml, _) = model_description::generate(interface());
    assert!(xml.contains(
        r#"<ScalarVariable name="uAbs" valueReference="74" description="magnitude of the torque u" causality="output" variability="continuous" initial="calculated">"#
    ));
    let index = interface().variables.len(); // uAbs is the last variable
    assert!(xml.contains(&format!(r#"<Unknown index="{index}" dependencies=""/>"#)));
    let base = Interface::new(&TS_FUZZY_MRAC).unwrap();
    assert_eq!(interface().variables.len(), base.variables.len() + 1);
    for (a, b) in base.variables.iter().zip(&interface().variables) {
        assert_eq!((&a.name, a.value_reference), (&b.name, b.value_reference));
    }
}

#[test]
fn the_new_output_is_dispatched_by_its_value_reference() {
    let log = Log::new(
        Arc::new(Fmi2Logger(linked::null_callbacks())),
        CString::new("plus").unwrap(),
        false,
    );
    let mut inst = Instance::new(spec(), log);
    assert_eq!(
        inst.setup_experiment("fmi2SetupExperiment", None, 0.0, None),
        Status::Ok
    );
    assert_eq!(
        inst.enter_initialization_mode("fmi2EnterInitializationMode"),
        Status::Ok
    );
    assert_eq!(inst.set_real("fmi2SetReal", &[0], &[0.3]), Status::Ok); // x[1]: off the reference
    assert_eq!(
        inst.exit_initialization_mode("fmi2ExitInitializationMode"),
        Status::Ok
    );
    assert_eq!(inst.do_step("fmi2DoStep", 0.0, 1e-3), Status::Ok);
    let mut out = [0.0; 2];
    assert_eq!(inst.get_real("fmi2GetReal", &[9, 74], &mut out), Status::Ok); // u, uAbs
    assert!(out[0] != 0.0, "the controller should act: u = {}", out[0]);
    assert_eq!(out[1], out[0].abs());
    assert_eq!(
        inst.set_real("fmi2SetReal", &[74], &[1.0]),
        Status::Error,
        "outputs are not settable"
    );
}

#[test]
fn the_new_output_is_documented() {
    let html = documentation::index_html(interface(), spec().guid);
    assert!(html.contains("<tr><td><code>uAbs</code></td><td>output</td><td>Real</td><td>74</td>"));
    let md = documentation::markdown_table(interface());
    assert!(md.contains("| `uAbs` | output | Real |  |  | N.m | magnitude of the torque u |"));
}
