//! Controller FMUs generated from a TS model file (docs/ts-model.md, issue 21): the interface
//! declared from the file through the same declaration machinery as the shipped models, the
//! `Model` over [`crate::control::ts_mrac::TsMrac`], and the resolver that builds the model at
//! instantiation from the file the FMU carries in `resources/ts-model.toml`, after checking that
//! the GUID the master passes is the hash of that file.
//!
//! Sampling as `TsFuzzyMrac`: one sample per `controlPeriod` on the grid t_start + k·period, a
//! communication step longer than the period refused, the input held between samples.

use super::controller_io::{check_state_len, next_sample_after, sample_counter, sample_due};
use super::documentation;
use crate::control::ts_model::{parse, ModelFileError, TsModel, MAX_ORDER};
use crate::control::ts_mrac::{TsDesign, TsMrac, TsOutput, TsState, TsTuning};
use crate::engine::model::{Model, ModelSpec, StepError};
use crate::engine::values::Values;
use crate::fmi::declaration::{Base, BoolVar, Decl, ModelDecl, Part, RealVar};
use crate::fmi::interface::Interface;
use crate::fmi::vocabulary::UnitDef;
use std::path::Path;
use std::sync::{Arc, Mutex};

/// The model file's name in the FMU's resources folder.
pub const RESOURCE_FILE: &str = "ts-model.toml";

/// Bumped when the generated interface or the design changes: part of the GUID.
const GENERATOR_VERSION: &str = "tsfuzzy_fmu ts-model generator 1";

const UNITS: &[UnitDef] = &[
    UnitDef::new("s", [0, 0, 1, 0]),
    UnitDef::new("1/s", [0, 0, -1, 0]),
];

/// The GUID of a generated model: the FNV-1a 128 hash of the generator version and the file.
pub fn guid_of_text(text: &str) -> String {
    let mut bytes = GENERATOR_VERSION.as_bytes().to_vec();
    bytes.push(b'\n');
    bytes.extend_from_slice(text.as_bytes());
    crate::fmi2::model_description::format_guid(crate::fmi2::model_description::fnv1a_128(&bytes))
}

/// Value references of a generated model (Reals; Booleans `adaptive` = 0,
/// `disturbanceCompensation` = 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GeneratedVars {
    n: u32,
    rules: u32,
    period: u32,
    u_max: u32,
    gamma_bar: u32,
    sigma: u32,
    y: u32,
    yd: u32,
    u: u32,
    e1: u32,
    v: u32,
    f_hat: u32,
    z: u32,
    xm: u32,
    k: u32,
    l: u32,
    /// The first measured derivative's input (after everything else: a file without
    /// `[measurements]` has the interface it had before they existed).
    dy: u32,
}

impl GeneratedVars {
    /// The value reference of `inputGainFactor`: after the measured derivatives.
    fn beta(&self, m: &TsModel) -> u32 {
        self.dy + m.measured.len() as u32
    }

    fn new(n: usize, rules: usize) -> Self {
        let (n, r) = (n as u32, rules as u32);
        let yd = 5;
        let u = yd + n + 1;
        let z = u + 4;
        let xm = z + n;
        let k = xm + n;
        Self {
            n,
            rules: r,
            period: 0,
            u_max: 1,
            gamma_bar: 2,
            sigma: 3,
            y: 4,
            yd,
            u,
            e1: u + 1,
            v: u + 2,
            f_hat: u + 3,
            z,
            xm,
            k,
            l: k + r * n,
            dy: k + r * n + r,
        }
    }
}

const ADAPTIVE: BoolVar = BoolVar(0);
const COMPENSATION: BoolVar = BoolVar(1);

/// The declarations of the model's variables (public interface of the generated FMU).
fn declarations(m: &TsModel) -> Vec<Decl> {
    let g = GeneratedVars::new(m.order, m.rules.len());
    let (n, r) = (g.n, g.rules);
    let mut decls = vec![
        Decl::parameter("controlPeriod", g.period, m.period)
            .above(0.0)
            .unit("s")
            .doc(
                "control period the design samples at (s); the controller samples once per period",
            ),
        Decl::parameter("uMax", g.u_max, m.u_max)
            .above(0.0)
            .tunable()
            .doc("symmetric limit of the plant input u"),
        Decl::parameter("gammaBar", g.gamma_bar, m.gamma_bar)
            .at_least(0.0)
            .tunable()
            .doc("normalised adaptation gain (gamma = gammaBar omega0^(n+1) / max b_j)"),
        Decl::parameter("sigma", g.sigma, m.sigma)
            .at_least(0.0)
            .tunable()
            .unit("1/s")
            .doc("leakage of the gains toward their initial values"),
        Decl::input("y", g.y, 0.0).doc("measured plant output y = z[1]"),
        Decl::input("yd", g.yd, 0.0).doc("desired output (the reference)"),
    ];
    for k in 1..=n {
        decls.push(
            Decl::input(YD_NAMES[k as usize - 1], g.yd + k, 0.0).doc(YD_DOCS[k as usize - 1]),
        );
    }
    decls.extend([
        Decl::output("u", g.u)
            .doc("plant input for the control period that follows, saturated at uMax"),
        Decl::output("e1", g.e1).doc("tracking error y - xm[1]"),
        Decl::output("V", g.v).doc("tracking part e^T P e of the Lyapunov function"),
        Decl::output("fHat", g.f_hat)
            .doc("lumped-disturbance estimate of the observer (in the unit of z[n]')"),
        Decl::output("zHat", g.z)
            .vector(n)
            .doc("estimated z[{1}] (y and its derivatives; z[1] is the measured y)"),
        Decl::output("xm", g.xm)
            .vector(n)
            .doc("reference-model state xm[{1}]"),
        Decl::output("K", g.k)
            .matrix(r, n)
            .doc("feedback gain of rule {1} on z[{2}]"),
        Decl::output("Lg", g.l)
            .vector(r)
            .doc("feed-forward gain of rule {1} on the reference input r"),
        Decl::boolean("adaptive", ADAPTIVE.0, true)
            .tunable()
            .doc("adapt the gains (false: the fixed nominal PDC gains)"),
        Decl::boolean("disturbanceCompensation", COMPENSATION.0, false)
            .tunable()
            .doc(
                "subtract the lumped-disturbance estimate fHat / b0 (estimator_input_gain) from u",
            ),
    ]);
    for (i, d) in m.measured.iter().enumerate() {
        let doc = if d.noise == 0.0 {
            format!(
                "measured {} of y (exact: zHat[{}] is this value)",
                YD_DOCS[d.order - 1].replacen(" of yd", "", 1),
                d.order + 1
            )
        } else {
            format!(
                "measured {} of y, noise {} (standard deviation per sample)",
                YD_DOCS[d.order - 1].replacen(" of yd", "", 1),
                d.noise
            )
        };
        decls.push(Decl::input(Y_NAMES[d.order - 1], g.dy + i as u32, 0.0).doc(leak(doc)));
    }
    if m.input_gain_id.is_some() {
        decls.push(Decl::output("inputGainFactor", g.beta(m)).doc(
            "identified factor beta on the rules' input gains (b = beta b_j; 1 = the file's)",
        ));
    }
    decls
}

fn leak(s: String) -> &'static str {
    Box::leak(s.into_boxed_str())
}

/// The measured derivatives' names (`[measurements] derivatives`).
const Y_NAMES: [&str; MAX_ORDER] = [
    "y_d1", "y_d2", "y_d3", "y_d4", "y_d5", "y_d6", "y_d7", "y_d8",
];

/// The reference derivatives' names, as TsFuzzyMrac's `qd_d1`...
const YD_NAMES: [&str; MAX_ORDER] = [
    "yd_d1", "yd_d2", "yd_d3", "yd_d4", "yd_d5", "yd_d6", "yd_d7", "yd_d8",
];
const YD_DOCS: [&str; MAX_ORDER] = [
    "first derivative of yd",
    "second derivative of yd",
    "third derivative of yd",
    "fourth derivative of yd",
    "fifth derivative of yd",
    "sixth derivative of yd",
    "seventh derivative of yd",
    "eighth derivative of yd",
];

/// A model file made into an FMU model: the checked model, its design at the file's period,
/// its interface and its GUID.
pub struct Generated {
    /// The checked model.
    pub model: TsModel,
    /// The file's text, as shipped in resources/.
    pub text: String,
    /// The GUID (hash of the text).
    pub guid: String,
    /// The interface declared from the file.
    pub interface: Interface,
    design: Arc<TsDesign>,
}

impl Generated {
    /// Check the file (format, design) and declare its interface; the error names the key.
    pub fn new(text: &str) -> Result<Self, ModelFileError> {
        let model = parse(text, true)?;
        if let Some(out) = &model.source_output {
            if out != &model.premise {
                return Err(ModelFileError::new(
                    "premise",
                    format!(
                        "the generated controller evaluates the memberships at the measured output y, but the premise {:?} is not the output {out:?} (source.output)",
                        model.premise
                    ),
                ));
            }
        }
        if super::registry::by_identifier(&model.name).is_some() {
            return Err(ModelFileError::new(
                "name",
                format!(
                    "{} is a model this library ships; choose another name",
                    model.name
                ),
            ));
        }
        let design = Arc::new(TsDesign::new(&model, model.period)?);
        let decls: &'static [Decl] = Box::leak(declarations(&model).into_boxed_slice());
        let parts: &'static [Part] = Box::leak(Box::new([Part {
            decls,
            base: Base::ZERO,
        }]));
        let decl = ModelDecl {
            model_identifier: Box::leak(model.name.clone().into_boxed_str()),
            description: Box::leak(
                format!(
                    "Adaptive Takagi-Sugeno fuzzy model-reference controller generated from {RESOURCE_FILE} (order {}, {} rules, premise {})",
                    model.order,
                    model.rules.len(),
                    model.premise
                )
                .into_boxed_str(),
            ),
            stop_time: 10.0,
            step_size: model.period,
            units: UNITS,
            parts,
        };
        let interface = Interface::new(&decl)
            .map_err(|e| ModelFileError::new("name", format!("interface: {e}")))?;
        Ok(Self {
            guid: guid_of_text(text),
            text: text.to_string(),
            model,
            interface,
            design,
        })
    }

    /// documentation/index.html: the variable table and the model file it was generated from.
    pub fn index_html(&self) -> String {
        let mut html = documentation::index_html(&self.interface, &self.guid);
        let esc = |s: &str| {
            s.replace('&', "&amp;")
                .replace('<', "&lt;")
                .replace('>', "&gt;")
        };
        let m = &self.model;
        let mut s = format!(
            "<h2>The model it was generated from</h2>\n<p>Order n = {}, z = [y, y', ..., y^(n-1)], premise <code>{}</code> on [{}, {}], {} rules zn' = a_j z + b_j u; reference model poles omega0 = {} rad/s times the {} pattern; control period {} s; observer bandwidth {} rad/s; uMax = {}, gammaBar = {}, sigma = {} 1/s (docs/ts-model.md).</p>\n",
            m.order,
            esc(&m.premise),
            m.premise_range.0,
            m.premise_range.1,
            m.rules.len(),
            m.omega0,
            m.pattern.name(),
            m.period,
            m.estimator_bandwidth,
            m.u_max,
            m.gamma_bar,
            m.sigma
        );
        if !m.measured.is_empty() {
            let list: Vec<String> = m
                .measured
                .iter()
                .map(|d| format!("y^({}) (input y_d{}, noise {})", d.order, d.order, d.noise))
                .collect();
            s += &format!(
                "<p>Measured derivatives, used by the observer with their declared noise (standard deviation per sample; the noise of y is {}): {}.</p>\n",
                m.y_noise.unwrap_or(f64::NAN),
                list.join(", ")
            );
        }
        s += "<table><tr><th>rule</th><th>a</th><th>b</th><th>membership</th></tr>\n";
        for (j, r) in m.rules.iter().enumerate() {
            s += &format!(
                "<tr><td>{}</td><td>{:?}</td><td>{:?}</td><td>{} {:?}</td></tr>\n",
                j + 1,
                &r.a[..m.order],
                r.b,
                r.membership.type_name(),
                r.membership
            );
        }
        s += &format!(
            "</table>\n<p>The file, as shipped in <code>resources/{RESOURCE_FILE}</code> (the GUID is its hash):</p>\n<pre>{}</pre>\n",
            esc(&self.text)
        );
        let at = html.rfind("</body>").unwrap_or(html.len());
        html.insert_str(at, &s);
        html
    }

    /// The model's table entry (leaked: a generated model lives as long as the library).
    fn leak_spec(self) -> &'static ModelSpec {
        let g: &'static Generated = Box::leak(Box::new(self));
        Box::leak(Box::new(ModelSpec {
            model_identifier: g.interface.model_identifier,
            guid: &g.guid,
            interface: Box::leak(Box::new(move || &g.interface)),
            create: Box::leak(Box::new(move || {
                Box::new(GeneratedModel::new(g)) as Box<dyn Model>
            })),
        }))
    }
}

/// Generated models built so far in this process, by GUID.
static BUILT: Mutex<Vec<&'static ModelSpec>> = Mutex::new(Vec::new());

/// The resolver of the FMI layers: the model of `resources/ts-model.toml` if its hash is `guid`.
pub fn resolve(guid: &str, resources: Option<&Path>) -> Result<&'static ModelSpec, String> {
    let mut built = BUILT.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(spec) = built.iter().find(|s| s.guid == guid) {
        return Ok(spec);
    }
    let Some(dir) = resources else {
        return Err("no resource location to look for a generated model in".into());
    };
    let path = dir.join(RESOURCE_FILE);
    let text = std::fs::read_to_string(&path)
        .map_err(|e| format!("no generated model either ({}: {e})", path.display()))?;
    let found = guid_of_text(&text);
    if found != guid {
        return Err(format!(
            "{} hashes to {found}: the model file and modelDescription.xml disagree",
            path.display()
        ));
    }
    let g = Generated::new(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let spec = g.leak_spec();
    built.push(spec);
    Ok(spec)
}

#[derive(Clone)]
struct Running {
    controller: TsMrac,
    period: f64,
    start_time: f64,
    next_sample: u64,
}

/// The FMU model of a generated controller.
#[derive(Clone)]
pub struct GeneratedModel {
    g: &'static Generated,
    vars: GeneratedVars,
    running: Option<Running>,
}

impl GeneratedModel {
    fn new(g: &'static Generated) -> Self {
        Self {
            g,
            vars: GeneratedVars::new(g.model.order, g.model.rules.len()),
            running: None,
        }
    }

    fn tuning(&self, v: &Values) -> TsTuning {
        let g = &self.vars;
        TsTuning {
            adaptive: v.boolean(ADAPTIVE),
            gamma_bar: v.real(RealVar(g.gamma_bar)),
            sigma: v.real(RealVar(g.sigma)),
            u_max: v.real(RealVar(g.u_max)),
            disturbance_compensation: v.boolean(COMPENSATION),
        }
    }

    fn inputs(&self, v: &Values) -> (f64, [f64; MAX_ORDER + 1]) {
        let mut yd = [0.0; MAX_ORDER + 1];
        for (i, x) in yd.iter_mut().enumerate().take(self.vars.n as usize + 1) {
            *x = v.real(RealVar(self.vars.yd + i as u32));
        }
        (v.real(RealVar(self.vars.y)), yd)
    }

    /// The measured derivatives, `dy[k]` = y^(k) for the declared k (0 elsewhere).
    fn measured(&self, v: &Values) -> [f64; MAX_ORDER] {
        let mut dy = [0.0; MAX_ORDER];
        for (i, d) in self.g.model.measured.iter().enumerate() {
            dy[d.order] = v.real(RealVar(self.vars.dy + i as u32));
        }
        dy
    }

    fn build(&self, v: &Values, start_time: f64) -> Result<Running, String> {
        let period = v.real(RealVar(self.vars.period));
        let design = if period == self.g.design.period {
            self.g.design.clone()
        } else {
            Arc::new(
                TsDesign::new(&self.g.model, period)
                    .map_err(|e| format!("controlPeriod = {period}: {e}"))?,
            )
        };
        Ok(Running {
            controller: TsMrac::new(design, self.tuning(v))?,
            period,
            start_time,
            next_sample: 0,
        })
    }

    fn write_outputs(&self, v: &mut Values, s: &TsState, out: &TsOutput) {
        let g = &self.vars;
        let (n, r) = (g.n as usize, g.rules as usize);
        v.set_real(RealVar(g.u), out.u);
        v.set_real(RealVar(g.e1), out.e1);
        v.set_real(RealVar(g.v), out.v);
        v.set_real(RealVar(g.f_hat), out.f_hat);
        for i in 0..n {
            v.set_real(RealVar(g.z + i as u32), out.z[i]);
            v.set_real(RealVar(g.xm + i as u32), s.xm[i]);
        }
        for j in 0..r {
            for i in 0..n {
                v.set_real(RealVar(g.k + (j * n + i) as u32), s.k[j][i]);
            }
            v.set_real(RealVar(g.l + j as u32), s.l[j]);
        }
        if self.g.model.input_gain_id.is_some() {
            v.set_real(RealVar(g.beta(&self.g.model)), s.gid[0]);
        }
    }
}

impl Model for GeneratedModel {
    fn initialize(&mut self, v: &mut Values, start_time: f64) -> Result<(), String> {
        let r = self.build(v, start_time)?;
        let (y, yd) = self.inputs(v);
        let dy = self.measured(v);
        let (state, out) = r.controller.initial_output_measured(y, &dy, &yd);
        self.write_outputs(v, &state, &out);
        self.running = Some(r);
        Ok(())
    }

    fn do_step(&mut self, v: &mut Values, t: f64, h: f64) -> Result<(), StepError> {
        let (y, yd) = self.inputs(v);
        let dy = self.measured(v);
        let Some(r) = self.running.as_mut() else {
            return Err(StepError::Error("controller not initialized".into()));
        };
        if !sample_due(t, h, r.period, r.start_time, r.next_sample).map_err(StepError::Error)? {
            return Ok(()); // between samples: the input is held
        }
        let saved = r.controller.state;
        let out = r.controller.step_measured(y, &dy, &yd, r.period);
        if !out.is_finite() || !r.controller.state.is_finite() {
            r.controller.state = saved;
            return Err(StepError::Discard {
                message: format!("controller diverged at t = {t}: input, gains, reference or observer state became non-finite; outputs keep their last finite values"),
                last_successful_time: t,
            });
        }
        r.next_sample = next_sample_after(t, r.period, r.start_time, r.next_sample);
        let state = r.controller.state;
        self.write_outputs(v, &state, &out);
        Ok(())
    }

    fn parameters_changed(&mut self, v: &mut Values) -> Result<(), String> {
        let tuning = self.tuning(v);
        tuning.validate()?;
        match self.running.as_mut() {
            Some(r) => r.controller.retune(tuning),
            None => Ok(()),
        }
    }

    fn internal_len(&self) -> usize {
        TsState::LEN + 1
    }

    fn save_internal(&self, out: &mut [f64]) {
        out.iter_mut().for_each(|x| *x = 0.0);
        if let (Some(r), true) = (&self.running, out.len() >= self.internal_len()) {
            r.controller.state.write_to(&mut out[..TsState::LEN]);
            out[TsState::LEN] = r.next_sample as f64;
        }
    }

    fn restore_internal(
        &mut self,
        v: &mut Values,
        initialized: bool,
        start_time: f64,
        buf: &[f64],
    ) -> Result<(), String> {
        check_state_len(buf, self.internal_len(), "controller")?;
        if !initialized {
            self.running = None;
            return Ok(());
        }
        let mut r = self.build(v, start_time)?;
        r.controller.state = TsState::read_from(&buf[..TsState::LEN])?;
        r.next_sample = sample_counter(buf[TsState::LEN], "controller")?;
        self.running = Some(r);
        Ok(())
    }

    fn box_clone(&self) -> Box<dyn Model> {
        Box::new(self.clone())
    }
}
