//! The cdylib driven through its real C ABI (dlopen + typed `extern "C"` pointers): symbol set,
//! instantiation checks, argument checks, the error state and its recoveries, debug logging,
//! unsupported optional functions, and FMU-state get/set/serialize/deserialize.
//! Run: `cargo test --test c_abi`.

mod common;

use common::*;
use std::ffi::{c_char, CString};
use std::ptr::{null, null_mut};
use tsfuzzy_fmu::fmi::BaseType;

const H: f64 = 1e-3;

fn initialized(info: &ModelInfo, name: &str) -> Fmu {
    let f = Fmu::new(info, name, false);
    f.initialize();
    f
}

fn instantiate_raw(
    name: Option<&str>,
    kind: i32,
    guid: Option<&str>,
    log: &Collector,
    with_callbacks: bool,
) -> Component {
    let api = api();
    let cb = callbacks(log);
    let name = name.map(|n| CString::new(n).unwrap());
    let guid = guid.map(|g| CString::new(g).unwrap());
    unsafe {
        (api.instantiate)(
            name.as_ref().map_or(null(), |n| n.as_ptr()),
            kind,
            guid.as_ref().map_or(null(), |g| g.as_ptr()),
            null(),
            if with_callbacks { &cb } else { null() },
            0,
            0,
        )
    }
}

#[test]
fn all_34_functions_resolve() {
    assert_eq!(FUNCTION_NAMES.len(), 34);
    let api = api();
    for name in FUNCTION_NAMES {
        let sym = format!("{name}\0");
        let p = unsafe { api.lib.get::<*const std::ffi::c_void>(sym.as_bytes()) };
        assert!(
            p.is_ok(),
            "{name} is not exported by {}",
            api.path.display()
        );
    }
}

#[test]
fn version_and_types_platform() {
    let api = api();
    let v = unsafe { std::ffi::CStr::from_ptr((api.get_version)()) };
    assert_eq!(v.to_str().unwrap(), "2.0");
    let p = unsafe { std::ffi::CStr::from_ptr((api.get_types_platform)()) };
    assert_eq!(p.to_str().unwrap(), "default");
}

#[test]
fn registry_guids_match_model_descriptions() {
    for m in models() {
        let xml = std::fs::read_to_string(format!(
            "{}/modelDescription/{}.xml",
            env!("CARGO_MANIFEST_DIR"),
            m.name()
        ))
        .expect("modelDescription xml");
        let needle = format!("guid=\"{}\"", m.guid.to_str().unwrap());
        assert!(
            xml.contains(&needle),
            "{}: {needle} not in the XML",
            m.name()
        );
    }
}

#[test]
fn wrong_guid_returns_null_and_logs_an_error() {
    let log = Collector::new();
    let c = instantiate_raw(
        Some("wrong"),
        CO_SIMULATION,
        Some("{00000000-0000-0000-0000-000000000000}"),
        &log,
        true,
    );
    assert!(c.is_null());
    let lines = log.lines();
    assert!(
        lines
            .iter()
            .any(|l| l.status == ERROR && l.message.contains("GUID")),
        "{lines:?}"
    );
    assert!(lines.iter().all(|l| l.format == "%s"));
    // Null and empty GUID.
    for g in [None, Some("")] {
        log.clear();
        assert!(instantiate_raw(Some("g"), CO_SIMULATION, g, &log, true).is_null());
        assert!(log.errors() >= 1, "{g:?}: {:?}", log.lines());
    }
}

#[test]
fn null_or_empty_instance_name_returns_null() {
    for m in models() {
        let guid = m.guid.to_str().unwrap();
        for name in [None, Some("")] {
            let log = Collector::new();
            let c = instantiate_raw(name, CO_SIMULATION, Some(guid), &log, true);
            assert!(c.is_null(), "{}: name {name:?} accepted", m.name());
            assert!(log.errors() >= 1, "{name:?}: no error logged");
        }
    }
}

#[test]
fn model_exchange_and_null_callbacks_return_null() {
    for m in models() {
        let guid = m.guid.to_str().unwrap();
        let log = Collector::new();
        let me = instantiate_raw(Some("me"), MODEL_EXCHANGE, Some(guid), &log, true);
        if m.iface.has_model_exchange() {
            assert!(!me.is_null(), "{}: Model Exchange refused", m.name());
            unsafe { (api().free_instance)(me) };
        } else {
            assert!(me.is_null(), "{}: Model Exchange accepted", m.name());
            assert!(log.contains("Model Exchange"), "{:?}", log.messages());
        }
        assert!(instantiate_raw(Some("x"), 7, Some(guid), &log, true).is_null());
        // No callback struct at all: NULL, and no crash trying to log.
        assert!(instantiate_raw(Some("nocb"), CO_SIMULATION, Some(guid), &log, false).is_null());
        // A valid instantiation works (the sanity check for the above).
        let c = instantiate_raw(Some("ok"), CO_SIMULATION, Some(guid), &log, true);
        assert!(!c.is_null());
        unsafe { (api().free_instance)(c) };
    }
}

#[test]
fn percent_signs_in_messages_are_not_format_directives() {
    let log = Collector::new();
    let c = instantiate_raw(
        Some("%s%n%x%p"),
        CO_SIMULATION,
        Some("{%s%s%s%n}"),
        &log,
        true,
    );
    assert!(c.is_null());
    let lines = log.lines();
    assert!(!lines.is_empty());
    for l in &lines {
        assert_eq!(l.format, "%s");
        assert_eq!(l.instance, "%s%n%x%p");
    }
    assert!(
        lines.iter().any(|l| l.message.contains("{%s%s%s%n}")),
        "{lines:?}"
    );
}

#[test]
fn do_step_before_initialization_is_an_illegal_call_sequence() {
    for m in models() {
        let f = Fmu::new(&m, "early", false);
        assert_eq!(f.do_step(0.0, H), ERROR);
        assert!(
            f.log
                .contains("illegal call sequence: fmi2DoStep in state instantiated"),
            "{}: {:?}",
            m.name(),
            f.log.messages()
        );
        f.assert_formats();
        // Also in initialization mode.
        let f = Fmu::new(&m, "early2", false);
        assert_eq!(f.enter_init(), OK);
        assert_eq!(f.do_step(0.0, H), ERROR);
        assert!(f
            .log
            .contains("illegal call sequence: fmi2DoStep in state initializationMode"));
    }
}

#[test]
fn set_real_unknown_value_reference_is_an_error() {
    for m in models() {
        for bad in [m.n_real, m.n_real + 1, 1_000_000, u32::MAX] {
            let f = Fmu::new(&m, "vr", false);
            assert_eq!(f.set_real(&[bad], &[0.0]), ERROR, "{} vr {bad}", m.name());
            assert!(
                f.log.contains("unknown value reference"),
                "{:?}",
                f.log.messages()
            );
            let f = initialized(&m, "vr2");
            assert_eq!(f.get_real(&[bad]).0, ERROR);
            let f = initialized(&m, "vr3");
            assert_eq!(f.get_integer(&[bad.max(m.n_integer)]).0, ERROR);
            let f = initialized(&m, "vr4");
            assert_eq!(f.get_boolean(&[bad.max(m.n_boolean)]).0, ERROR);
        }
        // A known reference mixed with an unknown one: refused as a whole.
        let f = Fmu::new(&m, "mix", false);
        let good = m.real_inputs.first().copied().unwrap_or(m.real_params[0]);
        assert_eq!(f.set_real(&[good, m.n_real], &[0.0, 0.0]), ERROR);
    }
}

#[test]
fn bad_step_sizes_are_errors() {
    for m in models() {
        for h in [0.0, -1.0, -0.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let f = initialized(&m, "h");
            assert_eq!(f.do_step(0.0, h), ERROR, "{} h = {h}", m.name());
            assert!(f.log.errors() >= 1);
            // The error state sticks: a valid step is now refused too.
            assert_eq!(f.do_step(0.0, H), ERROR);
        }
        for t in [f64::NAN, f64::INFINITY, 1.0, -1.0] {
            let f = initialized(&m, "t");
            assert_eq!(f.do_step(t, H), ERROR, "{} t = {t}", m.name());
        }
        // Past a defined stop time.
        let f = Fmu::new(&m, "stop", false);
        assert_eq!(f.setup(0.0, Some(0.002)), OK);
        assert_eq!(f.enter_init(), OK);
        assert_eq!(f.exit_init(), OK);
        assert_eq!(f.do_step(0.0, 0.001), OK);
        assert_eq!(f.do_step(0.001, 0.002), ERROR);
        // The controller refuses a step longer than its controlPeriod (it would skip samples).
        if m.name() == "TsFuzzyMrac" {
            let f = initialized(&m, "long");
            assert_eq!(f.do_step(0.0, 2e-3), ERROR);
            let msg = f.log.messages().join("\n");
            assert!(msg.contains("controlPeriod = 0.001"), "{msg}");
            assert_eq!(f.do_step(0.0, 5e-4), ERROR, "the error state sticks");
        }
        // A step needing more than the substep limit is refused, not integrated for minutes.
        // (Only models that integrate a plant, i.e. have maxInternalStep; a sampled controller
        // takes one sample per step whatever h is.)
        let f = initialized(&m, "huge");
        let t0 = std::time::Instant::now();
        let s = f.do_step(0.0, 1e12);
        assert!(
            t0.elapsed().as_secs_f64() < 5.0,
            "huge step took {:?}",
            t0.elapsed()
        );
        if m.iface.by_name("maxInternalStep").is_some() {
            assert_eq!(
                s,
                ERROR,
                "{}: a 1e12 s step returned {}",
                m.name(),
                status_name(s)
            );
            assert!(f.log.contains("internal steps"), "{:?}", f.log.messages());
        }
    }
}

#[test]
fn null_arrays_with_n_positive_are_errors() {
    let api = api();
    for m in models() {
        let vr = [0u32];
        let mut r = [0.0f64];
        let mut i = [0i32];
        let mut s: [FmiString; 1] = [null()];
        type Case = Box<dyn Fn(Component) -> Status>;
        let rp = r.as_mut_ptr() as usize;
        let ip = i.as_mut_ptr() as usize;
        let sp = s.as_mut_ptr() as usize;
        let vp = vr.as_ptr() as usize;
        let cases: Vec<(&str, Case)> = vec![
            (
                "GetReal vr",
                Box::new(move |c| unsafe { (api.get_real)(c, null(), 1, rp as *mut f64) }),
            ),
            (
                "GetReal value",
                Box::new(move |c| unsafe { (api.get_real)(c, vp as *const u32, 1, null_mut()) }),
            ),
            (
                "SetReal vr",
                Box::new(move |c| unsafe { (api.set_real)(c, null(), 1, rp as *const f64) }),
            ),
            (
                "SetReal value",
                Box::new(move |c| unsafe { (api.set_real)(c, vp as *const u32, 1, null()) }),
            ),
            (
                "GetInteger",
                Box::new(move |c| unsafe { (api.get_integer)(c, null(), 1, ip as *mut i32) }),
            ),
            (
                "SetInteger",
                Box::new(move |c| unsafe { (api.set_integer)(c, null(), 1, ip as *const i32) }),
            ),
            (
                "GetBoolean",
                Box::new(move |c| unsafe { (api.get_boolean)(c, null(), 1, ip as *mut i32) }),
            ),
            (
                "SetBoolean",
                Box::new(move |c| unsafe { (api.set_boolean)(c, null(), 1, ip as *const i32) }),
            ),
            (
                "GetString",
                Box::new(move |c| unsafe { (api.get_string)(c, null(), 1, sp as *mut FmiString) }),
            ),
            (
                "SetString",
                Box::new(move |c| unsafe {
                    (api.set_string)(c, null(), 1, sp as *const FmiString)
                }),
            ),
            (
                "SetDebugLogging",
                Box::new(|c| unsafe { (api.set_debug_logging)(c, 1, 1, null()) }),
            ),
            (
                "DeSerializeFMUstate",
                Box::new(|c| {
                    let mut st: FmuState = null_mut();
                    unsafe { (api.deserialize_fmu_state)(c, null(), 16, &mut st) }
                }),
            ),
        ];
        for (what, call) in &cases {
            let f = initialized(&m, "nullarr");
            assert_eq!(call(f.c), ERROR, "{}: {what}", m.name());
            assert!(f.log.errors() >= 1, "{what}: no error logged");
            // n = 0 with null arrays is a valid empty call in a fresh instance.
        }
        let f = initialized(&m, "empty");
        unsafe {
            assert_eq!((api.get_real)(f.c, null(), 0, null_mut()), OK);
            assert_eq!((api.set_real)(f.c, null(), 0, null()), OK);
            assert_eq!((api.get_integer)(f.c, null(), 0, null_mut()), OK);
            assert_eq!((api.get_boolean)(f.c, null(), 0, null_mut()), OK);
            assert_eq!((api.get_string)(f.c, null(), 0, null_mut()), OK);
            assert_eq!((api.set_string)(f.c, null(), 0, null()), OK);
        }
        assert_eq!(f.do_step(0.0, H), OK);
    }
}

#[test]
fn null_component_is_an_error_not_a_crash() {
    let api = api();
    let c: Component = null_mut();
    let vr = [0u32];
    let mut r = [0.0];
    let mut i = [0];
    let mut st: FmuState = null_mut();
    let mut size = 0usize;
    let mut status = 0;
    let mut sv: FmiString = null();
    let mut buf = [0 as c_char; 64];
    unsafe {
        let results = [
            (api.set_debug_logging)(c, 1, 0, null()),
            (api.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0),
            (api.enter_initialization_mode)(c),
            (api.exit_initialization_mode)(c),
            (api.terminate)(c),
            (api.reset)(c),
            (api.get_real)(c, vr.as_ptr(), 1, r.as_mut_ptr()),
            (api.get_integer)(c, vr.as_ptr(), 1, i.as_mut_ptr()),
            (api.get_boolean)(c, vr.as_ptr(), 1, i.as_mut_ptr()),
            (api.get_string)(c, vr.as_ptr(), 1, &mut sv),
            (api.set_real)(c, vr.as_ptr(), 1, r.as_ptr()),
            (api.set_integer)(c, vr.as_ptr(), 1, i.as_ptr()),
            (api.set_boolean)(c, vr.as_ptr(), 1, i.as_ptr()),
            (api.set_string)(c, vr.as_ptr(), 1, &sv),
            (api.get_fmu_state)(c, &mut st),
            (api.set_fmu_state)(c, st),
            (api.free_fmu_state)(c, &mut st),
            (api.serialized_fmu_state_size)(c, st, &mut size),
            (api.serialize_fmu_state)(c, st, buf.as_mut_ptr(), buf.len()),
            (api.deserialize_fmu_state)(c, buf.as_ptr(), buf.len(), &mut st),
            (api.get_directional_derivative)(
                c,
                vr.as_ptr(),
                1,
                vr.as_ptr(),
                1,
                r.as_ptr(),
                r.as_mut_ptr(),
            ),
            (api.set_real_input_derivatives)(c, vr.as_ptr(), 1, i.as_ptr(), r.as_ptr()),
            (api.get_real_output_derivatives)(c, vr.as_ptr(), 1, i.as_ptr(), r.as_mut_ptr()),
            (api.do_step)(c, 0.0, H, 0),
            (api.cancel_step)(c),
            (api.get_status)(c, DO_STEP_STATUS, &mut status),
            (api.get_real_status)(c, LAST_SUCCESSFUL_TIME, r.as_mut_ptr()),
            (api.get_integer_status)(c, 0, i.as_mut_ptr()),
            (api.get_boolean_status)(c, TERMINATED, i.as_mut_ptr()),
            (api.get_string_status)(c, 0, &mut sv),
        ];
        for (k, s) in results.iter().enumerate() {
            assert_eq!(
                *s,
                ERROR,
                "call #{k} with a null component returned {}",
                status_name(*s)
            );
        }
        (api.free_instance)(c);
    }
    assert!(st.is_null());
}

#[test]
fn reset_then_second_run_is_bit_identical() {
    for m in models() {
        let f = initialized(&m, "reset");
        let (a, _) = run_steps(&f, 3, 0, 300, 0.0, H);
        assert_eq!(f.reset(), OK);
        f.initialize();
        let (b, _) = run_steps(&f, 3, 0, 300, 0.0, H);
        assert_eq!(
            first_difference(&a, &b),
            None,
            "{}: run after fmi2Reset differs",
            m.name()
        );
        // ... and equal to a fresh instance.
        let g = initialized(&m, "fresh");
        let (c, _) = run_steps(&g, 3, 0, 300, 0.0, H);
        assert_eq!(
            first_difference(&a, &c),
            None,
            "{}: fresh instance differs",
            m.name()
        );
        // Reset also discards parameters set before: set a parameter, reset, compare start values.
        let h = Fmu::new(&m, "params", false);
        let p = m.real_params[0];
        let (_, before) = {
            assert_eq!(h.enter_init(), OK);
            h.get_real(&[p])
        };
        assert_eq!(h.set_real(&[p], &[before[0] * 1.5 + 1.0]), OK);
        assert_eq!(h.reset(), OK);
        assert_eq!(h.enter_init(), OK);
        assert_eq!(h.get_real(&[p]).1[0].to_bits(), before[0].to_bits());
    }
}

#[test]
fn after_an_error_only_recovery_calls_work() {
    let api = api();
    for m in models() {
        let f = initialized(&m, "err");
        let (_, t) = run_steps(&f, 1, 0, 10, 0.0, H);
        let mut saved: FmuState = null_mut();
        assert_eq!(f.get_state(&mut saved), OK);
        let (_, reference) = f.get_real(&m.all_real_vrs());
        // Enter the error state.
        assert_eq!(f.do_step(t, -1.0), ERROR);
        // Refused now:
        let input = m.real_inputs.first().copied();
        assert_eq!(
            f.do_step(t, H),
            ERROR,
            "{}: DoStep after an error",
            m.name()
        );
        if let Some(u) = input {
            assert_eq!(f.set_real(&[u], &[0.0]), ERROR, "SetReal after an error");
        }
        assert_eq!(f.setup(0.0, None), ERROR);
        assert_eq!(f.enter_init(), ERROR);
        assert_eq!(f.exit_init(), ERROR);
        assert_eq!(f.terminate(), ERROR);
        assert!(f
            .log
            .contains("illegal call sequence: fmi2DoStep in state error"));
        let mut st = 0;
        assert_eq!(
            unsafe { (api.get_status)(f.c, DO_STEP_STATUS, &mut st) },
            ERROR
        );
        // Allowed (debugging): fmi2GetReal, and the FMU-state functions.
        let (s, now) = f.get_real(&m.all_real_vrs());
        assert_eq!(s, OK, "GetReal in the error state");
        assert_eq!(
            now.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            reference.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            "the refused calls changed values"
        );
        let mut in_error: FmuState = null_mut();
        assert_eq!(f.get_state(&mut in_error), OK);
        // Recovery 1: fmi2SetFMUstate to a state saved before the error.
        assert_eq!(f.set_state(saved), OK);
        assert_eq!(
            f.do_step(t, H),
            OK,
            "{}: after SetFMUstate: {:?}",
            m.name(),
            f.log.messages()
        );
        // Restoring the error-state snapshot puts the instance back into the error state.
        assert_eq!(f.set_state(in_error), OK);
        assert_eq!(f.do_step(t, H), ERROR);
        // Recovery 2: fmi2Reset.
        assert_eq!(f.reset(), OK);
        assert_eq!(
            f.do_step(0.0, H),
            ERROR,
            "reset goes to instantiated, not stepComplete"
        );
        assert_eq!(f.reset(), OK);
        f.initialize();
        let (a, _) = run_steps(&f, 5, 0, 50, 0.0, H);
        let g = initialized(&m, "ref");
        let (b, _) = run_steps(&g, 5, 0, 50, 0.0, H);
        assert_eq!(
            first_difference(&a, &b),
            None,
            "{}: run after recovery differs",
            m.name()
        );
        assert_eq!(f.free_state(&mut saved), OK);
        assert_eq!(f.free_state(&mut in_error), OK);
        assert!(saved.is_null() && in_error.is_null());
        f.assert_formats();
    }
}

#[test]
fn terminate_then_only_get_reset_free() {
    for m in models() {
        let f = initialized(&m, "term");
        run_steps(&f, 2, 0, 5, 0.0, H);
        assert_eq!(f.terminate(), OK);
        assert_eq!(f.get_real(&m.all_real_vrs()).0, OK);
        assert_eq!(f.do_step(5.0 * H, H), ERROR);
        assert!(f
            .log
            .contains("illegal call sequence: fmi2DoStep in state terminated"));
        assert_eq!(f.reset(), OK);
        f.initialize();
        assert_eq!(f.do_step(0.0, H), OK);
    }
}

fn set_debug_logging(f: &Fmu, on: bool, cats: &[&str]) -> Status {
    let owned: Vec<CString> = cats.iter().map(|c| CString::new(*c).unwrap()).collect();
    let ptrs: Vec<FmiString> = owned.iter().map(|c| c.as_ptr()).collect();
    unsafe { (api().set_debug_logging)(f.c, on as Boolean, ptrs.len(), ptrs.as_ptr()) }
}

#[test]
fn debug_logging_categories() {
    for m in models() {
        let f = Fmu::new(&m, "dbg", false);
        assert_eq!(set_debug_logging(&f, true, &["noSuchCategory"]), ERROR);
        assert!(
            f.log.contains("unknown log category"),
            "{:?}",
            f.log.messages()
        );

        let f = Fmu::new(&m, "calls", false);
        f.initialize();
        assert!(
            !f.log.lines().iter().any(|l| l.category == "logCalls"),
            "trace lines without logCalls: {:?}",
            f.log.lines()
        );
        assert_eq!(set_debug_logging(&f, true, &["logCalls"]), OK);
        f.log.clear();
        assert_eq!(f.get_real(&[0]).0, OK);
        assert_eq!(f.do_step(0.0, H), OK);
        let lines = f.log.lines();
        assert!(
            lines
                .iter()
                .any(|l| l.category == "logCalls" && l.message.contains("fmi2GetReal")),
            "{lines:?}"
        );
        assert!(
            lines.iter().any(|l| l.message.contains("fmi2DoStep")),
            "{lines:?}"
        );
        assert!(lines
            .iter()
            .all(|l| l.status == OK && l.instance == "calls"));
        // Off again: no more trace lines.
        assert_eq!(set_debug_logging(&f, false, &["logCalls"]), OK);
        f.log.clear();
        assert_eq!(f.do_step(H, H), OK);
        assert!(f.log.lines().is_empty(), "{:?}", f.log.lines());
        // loggingOn = true at instantiation enables the trace.
        let g = Fmu::new(&m, "on", true);
        g.initialize();
        assert!(g.log.lines().iter().any(|l| l.category == "logCalls"));
        // All categories off: even errors are silent, but still returned.
        let h = Fmu::new(&m, "quiet", false);
        assert_eq!(set_debug_logging(&h, false, &[]), OK);
        assert_eq!(h.do_step(0.0, H), ERROR);
        assert!(h.log.lines().is_empty(), "{:?}", h.log.lines());
        f.assert_formats();
        g.assert_formats();
    }
}

#[test]
fn unsupported_optional_functions_are_errors_with_a_log_line() {
    let api = api();
    for m in models() {
        let vr = [m.real_outputs[0]];
        let known = [m.real_inputs.first().copied().unwrap_or(m.real_params[0])];
        let order = [1i32];
        let dv = [1.0];
        let mut out = [0.0];
        type Case = fn(
            &common::Api,
            Component,
            *const u32,
            *const u32,
            *const i32,
            *const f64,
            *mut f64,
        ) -> Status;
        let cases: [(&str, Case); 3] = [
            (
                "fmi2GetDirectionalDerivative",
                |a, c, vr, known, _o, dv, out| unsafe {
                    (a.get_directional_derivative)(c, vr, 1, known, 1, dv, out)
                },
            ),
            (
                "fmi2SetRealInputDerivatives",
                |a, c, _vr, known, o, dv, _out| unsafe {
                    (a.set_real_input_derivatives)(c, known, 1, o, dv)
                },
            ),
            (
                "fmi2GetRealOutputDerivatives",
                |a, c, vr, _k, o, _dv, out| unsafe {
                    (a.get_real_output_derivatives)(c, vr, 1, o, out)
                },
            ),
        ];
        for (name, call) in cases {
            let f = initialized(&m, "unsup");
            assert_eq!(f.do_step(0.0, H), OK);
            let s = call(
                api,
                f.c,
                vr.as_ptr(),
                known.as_ptr(),
                order.as_ptr(),
                dv.as_ptr(),
                out.as_mut_ptr(),
            );
            assert_eq!(s, ERROR, "{}: {name}", m.name());
            let lines = f.log.lines();
            assert!(
                lines.iter().any(|l| l.status == ERROR
                    && l.message.contains(name)
                    && l.message.contains("not supported")),
                "{name}: {lines:?}"
            );
        }
    }
}

#[test]
fn cancel_step_and_status_queries() {
    let api = api();
    for m in models() {
        let f = initialized(&m, "status");
        assert_eq!(f.do_step(0.0, H), OK);
        let mut st = -1;
        assert_eq!(
            unsafe { (api.get_status)(f.c, DO_STEP_STATUS, &mut st) },
            OK
        );
        assert_eq!(st, OK);
        let mut t = f64::NAN;
        assert_eq!(
            unsafe { (api.get_real_status)(f.c, LAST_SUCCESSFUL_TIME, &mut t) },
            OK
        );
        assert_eq!(t.to_bits(), H.to_bits());
        let mut b = -1;
        assert_eq!(
            unsafe { (api.get_boolean_status)(f.c, TERMINATED, &mut b) },
            OK
        );
        assert_eq!(b, 0);
        // Kinds that are not available: fmi2Discard, the instance stays usable.
        let mut i = 0;
        let mut s: FmiString = null();
        assert_eq!(
            unsafe { (api.get_status)(f.c, PENDING_STATUS, &mut st) },
            DISCARD
        );
        assert_eq!(unsafe { (api.get_integer_status)(f.c, 0, &mut i) }, DISCARD);
        assert_eq!(
            unsafe { (api.get_string_status)(f.c, PENDING_STATUS, &mut s) },
            DISCARD
        );
        assert_eq!(f.do_step(H, H), OK);
        // fmi2CancelStep: DoStep is synchronous, so there is never a step in progress.
        assert_eq!(unsafe { (api.cancel_step)(f.c) }, ERROR);
        assert_eq!(f.do_step(2.0 * H, H), ERROR);
    }
}

#[test]
fn refused_set_changes_nothing() {
    // A call refused as a whole must not write any of its values (checked via fmi2Get, which is
    // allowed in the error state). Covers Real, Integer and Boolean, including calls with more
    // than 16 booleans (fmi2SetBoolean works in chunks of 16).
    for m in models() {
        // Real: finite values for every settable parameter, then one NaN at the end.
        {
            let f = Fmu::new(&m, "real", false);
            let vrs: Vec<Vr> = m
                .real_params
                .iter()
                .chain(&m.real_inputs)
                .copied()
                .collect();
            let (_, before) = {
                assert_eq!(f.enter_init(), OK);
                f.get_real(&vrs)
            };
            let mut vals: Vec<f64> = before.iter().map(|v| v + 0.125).collect();
            *vals.last_mut().unwrap() = f64::NAN;
            assert_eq!(f.set_real(&vrs, &vals), ERROR);
            let (s, after) = f.get_real(&vrs);
            assert_eq!(s, OK);
            assert_eq!(
                before.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                after.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                "{}: a refused fmi2SetReal wrote values",
                m.name()
            );
        }
        // Integer: an enumeration out of range at the end.
        if let Some(&e) = m
            .integer_params
            .iter()
            .find(|&&v| m.enum_items(v).is_some())
        {
            let f = Fmu::new(&m, "int", false);
            assert_eq!(f.enter_init(), OK);
            let (_, before) = f.get_integer(&[e]);
            let n = m.enum_items(e).unwrap() as i32;
            let other = if before[0] == 1 { n } else { 1 };
            let vrs = [e, e];
            let vals = [other, n + 1];
            assert_eq!(
                unsafe { (api().set_integer)(f.c, vrs.as_ptr(), 2, vals.as_ptr()) },
                ERROR
            );
            assert_eq!(
                f.get_integer(&[e]).1,
                before,
                "{}: a refused fmi2SetInteger wrote values",
                m.name()
            );
        }
        // Boolean: 16 valid writes of a flipped value, then an unknown reference.
        if let Some(&b) = m.boolean_params.first() {
            let f = Fmu::new(&m, "bool", false);
            assert_eq!(f.enter_init(), OK);
            let (_, before) = f.get_boolean(&[b]);
            let mut vrs = vec![b; 16];
            vrs.push(m.n_boolean); // unknown
            let vals = [if before[0] != 0 { 0 } else { 1 }; 17];
            assert_eq!(
                unsafe { (api().set_boolean)(f.c, vrs.as_ptr(), 17, vals.as_ptr()) },
                ERROR
            );
            assert_eq!(
                f.get_boolean(&[b]).1,
                before,
                "{}: a refused fmi2SetBoolean (17 values, the 17th unknown) wrote the first 16",
                m.name()
            );
        } else {
            eprintln!(
                "{}: no Boolean parameters, fmi2SetBoolean atomicity not exercised",
                m.name()
            );
        }
    }
}

#[test]
fn outputs_and_fixed_parameters_cannot_be_set_after_initialization() {
    for m in models() {
        let f = initialized(&m, "out");
        assert_eq!(
            f.set_real(&[m.real_outputs[0]], &[1.0]),
            ERROR,
            "{}: output set",
            m.name()
        );
        let f = Fmu::new(&m, "out2", false);
        assert_eq!(
            f.set_real(&[m.real_outputs[0]], &[1.0]),
            ERROR,
            "output set before init"
        );
        for &p in &m.real_params {
            if !m.settable(BaseType::Real, p, true) {
                let f = initialized(&m, "fixed");
                assert_eq!(
                    f.set_real(&[p], &[1.0]),
                    ERROR,
                    "{}: fixed parameter {p} set while stepping",
                    m.name()
                );
            }
        }
        for &u in &m.real_inputs {
            let f = initialized(&m, "in");
            assert_eq!(f.set_real(&[u], &[0.01]), OK);
            assert_eq!(f.set_real(&[u], &[f64::INFINITY]), ERROR);
        }
    }
}

// ------------------------------------------------------------------ FMU state

#[test]
fn fmu_state_round_trip_is_bit_identical() {
    for m in models() {
        let f = initialized(&m, "state");
        let (_, t) = run_steps(&f, 11, 0, 100, 0.0, H);
        let mut s: FmuState = null_mut();
        assert_eq!(f.get_state(&mut s), OK);
        assert!(!s.is_null());
        let bytes = f.serialize(s);
        let (a, ta) = run_steps(&f, 11, 100, 100, t, H);

        // Get/Set on the same instance.
        assert_eq!(f.set_state(s), OK);
        let (b, tb) = run_steps(&f, 11, 100, 100, t, H);
        assert_eq!(
            first_difference(&a, &b),
            None,
            "{}: SetFMUstate continuation differs",
            m.name()
        );
        assert_eq!(ta.to_bits(), tb.to_bits());

        // Overwriting an existing state in place with fmi2GetFMUstate, then restoring it.
        let old = s;
        assert_eq!(f.get_state(&mut s), OK);
        assert_eq!(s, old, "GetFMUstate on an existing state should reuse it");
        let (c1, _) = run_steps(&f, 12, 200, 20, tb, H);
        assert_eq!(f.set_state(s), OK);
        let (c2, _) = run_steps(&f, 12, 200, 20, tb, H);
        assert_eq!(first_difference(&c1, &c2), None);

        // Serialize -> deserialize on a fresh (not even initialized) instance -> continue.
        let g = Fmu::new(&m, "other", false);
        let mut d: FmuState = null_mut();
        assert_eq!(g.deserialize(&bytes, &mut d), OK, "{:?}", g.log.messages());
        assert!(!d.is_null());
        assert_eq!(g.serialize(d), bytes, "re-serialization differs");
        assert_eq!(g.set_state(d), OK);
        let (e, te) = run_steps(&g, 11, 100, 100, t, H);
        assert_eq!(
            first_difference(&a, &e),
            None,
            "{}: deserialized continuation differs",
            m.name()
        );
        assert_eq!(ta.to_bits(), te.to_bits());
        // Deserializing into an existing state overwrites it.
        let before = d;
        assert_eq!(g.deserialize(&bytes, &mut d), OK);
        assert_eq!(d, before);

        // Too small / null buffers for SerializeFMUstate.
        let mut small = vec![0u8; bytes.len() - 1];
        assert_eq!(
            unsafe {
                (api().serialize_fmu_state)(g.c, d, small.as_mut_ptr() as *mut Byte, small.len())
            },
            ERROR
        );
        assert_eq!(
            unsafe { (api().serialize_fmu_state)(g.c, d, null_mut(), bytes.len()) },
            ERROR
        );
        assert_eq!(
            unsafe { (api().serialized_fmu_state_size)(g.c, d, null_mut()) },
            ERROR
        );
        assert_eq!(unsafe { (api().set_fmu_state)(g.c, null_mut()) }, ERROR);

        assert_eq!(g.free_state(&mut d), OK);
        assert!(d.is_null());
        assert_eq!(g.free_state(&mut d), OK, "freeing a null state is a no-op");
        assert_eq!(f.free_state(&mut s), OK);
    }
}

#[test]
fn fmu_state_saved_before_initialization_restores_instantiated() {
    for m in models() {
        let f = Fmu::new(&m, "early", false);
        let mut s: FmuState = null_mut();
        assert_eq!(f.get_state(&mut s), OK);
        let bytes = f.serialize(s);
        f.initialize();
        let (a, _) = run_steps(&f, 4, 0, 20, 0.0, H);
        assert_eq!(f.set_state(s), OK);
        assert_eq!(
            f.do_step(0.0, H),
            ERROR,
            "the restored state is 'instantiated'"
        );
        assert_eq!(f.set_state(s), OK);
        f.initialize();
        let (b, _) = run_steps(&f, 4, 0, 20, 0.0, H);
        assert_eq!(first_difference(&a, &b), None);
        let g = Fmu::new(&m, "early2", false);
        let mut d: FmuState = null_mut();
        assert_eq!(g.deserialize(&bytes, &mut d), OK);
        assert_eq!(g.set_state(d), OK);
        g.initialize();
        let (c, _) = run_steps(&g, 4, 0, 20, 0.0, H);
        assert_eq!(first_difference(&a, &c), None);
        g.free_state(&mut d);
        f.free_state(&mut s);
    }
}

/// FNV-1a 64, written here independently of the library, to forge well-formed buffers.
fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf29ce484222325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x100000001b3);
    }
    h
}

fn reseal(buf: &mut [u8]) {
    let n = buf.len();
    let sum = fnv1a(&buf[..n - 8]);
    buf[n - 8..].copy_from_slice(&sum.to_le_bytes());
}

#[test]
fn deserialize_refuses_corrupted_truncated_and_foreign_states() {
    for m in models() {
        let f = initialized(&m, "ser");
        run_steps(&f, 9, 0, 30, 0.0, H);
        let mut s: FmuState = null_mut();
        assert_eq!(f.get_state(&mut s), OK);
        let bytes = f.serialize(s);
        f.free_state(&mut s);

        // One instance for all refusals: fmi2DeSerializeFMUstate is legal in the error state.
        let g = Fmu::new(&m, "victim", false);
        let mut d: FmuState = null_mut();
        let expect_refused = |buf: &[u8], what: &str, d: &mut FmuState| {
            g.log.clear();
            let st = g.deserialize(buf, d);
            assert_eq!(st, ERROR, "{}: {what} accepted", m.name());
            assert!(d.is_null(), "{what}: state pointer written on refusal");
            assert!(g.log.errors() >= 1, "{what}: no error logged");
        };
        // Every single flipped byte (all bits, and one bit).
        for i in 0..bytes.len() {
            for mask in [0xffu8, 0x01, 0x80] {
                let mut b = bytes.clone();
                b[i] ^= mask;
                expect_refused(&b, &format!("byte {i} ^ {mask:#x}"), &mut d);
            }
        }
        // Every truncation, and padding.
        for len in 0..bytes.len() {
            expect_refused(&bytes[..len], &format!("truncated to {len}"), &mut d);
        }
        let mut padded = bytes.clone();
        padded.push(0);
        expect_refused(&padded, "padded by one byte", &mut d);
        // Wrong format version (with a correct checksum).
        for v in [0u32, 2, 0xffff_ffff] {
            let mut b = bytes.clone();
            b[8..12].copy_from_slice(&v.to_le_bytes());
            reseal(&mut b);
            expect_refused(&b, &format!("version {v}"), &mut d);
            assert!(g.log.contains("format version"), "{:?}", g.log.messages());
        }
        // Correct checksum, but a wrong declared length / unknown machine state / wrong GUID.
        {
            let mut b = bytes.clone();
            b[12] ^= 1;
            reseal(&mut b);
            expect_refused(&b, "declared length", &mut d);
            let glen = u32::from_le_bytes(bytes[20..24].try_into().unwrap()) as usize;
            let state_at = 24 + glen;
            let mut b = bytes.clone();
            b[state_at..state_at + 4].copy_from_slice(&0x40000u32.to_le_bytes());
            reseal(&mut b);
            expect_refused(&b, "machine state code", &mut d);
            let mut b = bytes.clone();
            b[25] ^= 0x20; // a GUID character
            reseal(&mut b);
            expect_refused(&b, "GUID", &mut d);
            assert!(g.log.contains("GUID"));
        }
        expect_refused(&[0u8; 4096], "zeros", &mut d);
        // After all refusals the intact buffer is still accepted.
        assert_eq!(g.deserialize(&bytes, &mut d), OK, "{:?}", g.log.messages());
        assert_eq!(g.set_state(d), OK);
        assert_eq!(g.do_step(30.0 * H, H), OK, "{:?}", g.log.messages());
        g.free_state(&mut d);
    }
}

#[test]
fn state_from_another_model_is_refused() {
    let ms = models();
    if ms.len() < 2 {
        eprintln!(
            "only {} model registered: cross-model FMU-state test skipped",
            ms.len()
        );
        return;
    }
    for a in &ms {
        let fa = initialized(a, "a");
        run_steps(&fa, 1, 0, 5, 0.0, H);
        let mut sa: FmuState = null_mut();
        assert_eq!(fa.get_state(&mut sa), OK);
        let bytes = fa.serialize(sa);
        for b in ms.iter().filter(|b| b.name() != a.name()) {
            let fb = initialized(b, "b");
            let mut d: FmuState = null_mut();
            assert_eq!(
                fb.deserialize(&bytes, &mut d),
                ERROR,
                "{} state into {}",
                a.name(),
                b.name()
            );
            assert!(d.is_null());
            let fb = initialized(b, "b2");
            assert_eq!(
                fb.set_state(sa),
                ERROR,
                "{} FMUstate set on {}",
                a.name(),
                b.name()
            );
            assert!(fb.log.contains("another model"), "{:?}", fb.log.messages());
        }
        fa.free_state(&mut sa);
    }
}

#[test]
fn garbage_fmu_state_pointers_are_refused() {
    for m in models() {
        let f = initialized(&m, "garbage");
        // 8-byte aligned junk that is large enough for any field read.
        let mut junk = vec![0x5a5a_5a5a_5a5a_5a5au64; 512];
        let p = junk.as_mut_ptr() as FmuState;
        assert_eq!(f.set_state(p), ERROR);
        let mut q = p;
        assert_eq!(f.get_state(&mut q), ERROR);
        assert_eq!(q, p, "GetFMUstate overwrote a foreign pointer");
        let mut size = 0usize;
        assert_eq!(
            unsafe { (api().serialized_fmu_state_size)(f.c, p, &mut size) },
            ERROR
        );
        assert_eq!(f.free_state(&mut q), ERROR);
        assert_eq!(unsafe { (api().get_fmu_state)(f.c, null_mut()) }, ERROR);
        assert!(
            junk.iter().all(|&w| w == 0x5a5a_5a5a_5a5a_5a5a),
            "junk memory was written"
        );
    }
}

#[test]
fn tiny_positive_parameters_never_make_a_step_hang() {
    // Every Real parameter set to a tiny positive value: fmi2ExitInitializationMode may refuse
    // it, but if it is accepted, a 1 ms step must come back (any status) within 10 s.
    use std::sync::mpsc;
    for m in models() {
        for &p in &m.real_params {
            let name = m.variable(BaseType::Real, p).unwrap().name.clone();
            for tiny in [1e-12, f64::MIN_POSITIVE] {
                let (tx, rx) = mpsc::channel();
                let info = m.clone();
                std::thread::spawn(move || {
                    let f = Fmu::new(&info, "tiny", false);
                    assert_eq!(f.enter_init(), OK);
                    assert_eq!(f.set_real(&[p], &[tiny]), OK);
                    let exit = f.exit_init();
                    let step = if exit == OK {
                        Some(f.do_step(0.0, 1e-3))
                    } else {
                        None
                    };
                    let _ = tx.send((exit, step));
                });
                match rx.recv_timeout(std::time::Duration::from_secs(10)) {
                    Ok(_) => {}
                    Err(_) => panic!(
                        "{}: with {name} = {tiny:e}, fmi2DoStep(h = 1e-3) did not return within 10 s (the thread is still running)",
                        m.name()
                    ),
                }
            }
        }
    }
}
