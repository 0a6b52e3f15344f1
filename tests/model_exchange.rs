//! FMI 2.0 Model Exchange of the plant through the exported C ABI: the ME state machine
//! (illegal calls answer fmi2Error and log), the state vector, and the derivatives against
//! Eq. (27) written out here (docs/formulation.md D1: k/J in row 4), not the crate's own plant code.

mod common;

use common::model_exchange::*;
use common::*;
use std::ffi::CString;
use std::ptr::null_mut;

fn plant() -> ModelInfo {
    models()
        .into_iter()
        .find(|m| m.name() == "FlexibleJoint")
        .expect("FlexibleJoint")
}

fn vr(info: &ModelInfo, name: &str) -> Vr {
    info.iface.by_name(name).expect(name).value_reference
}

/// An ME instance of the plant, or NULL.
fn instantiate(info: &ModelInfo, log: &Collector) -> Component {
    let cb = callbacks(log);
    let name = CString::new("me").unwrap();
    // SAFETY: valid strings and callbacks for the duration of the call.
    unsafe {
        (api().instantiate)(
            name.as_ptr(),
            MODEL_EXCHANGE,
            info.guid.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0,
        )
    }
}

/// Eq. (27) with the paper's parameters (the FMU's defaults).
fn reference_derivatives(t: f64, x: [f64; 4], u: f64) -> [f64; 4] {
    let (i, j, l, g, k) = (0.03, 0.004, 1.0, 9.8, 31.0);
    let m = 0.2687 + 0.15 * (3.0 * std::f64::consts::PI * t).sin();
    let spring = k * (x[0] - x[2]);
    [
        x[1],
        (-m * g * l * x[0].sin() - spring) / i,
        x[3],
        (spring + u) / j,
    ]
}

#[test]
fn only_models_with_states_accept_model_exchange() {
    for m in models() {
        let log = Collector::new();
        let c = instantiate(&m, &log);
        assert_eq!(
            c.is_null(),
            !m.iface.has_model_exchange(),
            "{}: {:?}",
            m.name(),
            log.messages()
        );
        if !c.is_null() {
            unsafe { (api().free_instance)(c) };
        }
    }
    assert!(plant().iface.has_model_exchange());
}

#[test]
fn derivatives_follow_time_states_and_input() {
    let (info, f) = (plant(), me());
    let log = Collector::new();
    let c = instantiate(&info, &log);
    let a = api();
    let mut x = [0.0; 4];
    let mut dx = [0.0; 4];
    let mut info_out = EventInfo::default();
    unsafe {
        assert_eq!((a.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!((a.enter_initialization_mode)(c), OK);
        assert_eq!((f.get_states)(c, x.as_mut_ptr(), 4), OK);
        assert_eq!((a.exit_initialization_mode)(c), OK);
        // event mode: the event iteration ends at once
        assert_eq!((f.new_discrete_states)(c, &mut info_out), OK);
        assert_eq!(info_out.new_discrete_states_needed, 0);
        assert_eq!(info_out.next_event_time_defined, 0);
        assert_eq!((f.enter_continuous)(c), OK);
        assert_eq!((f.get_event_indicators)(c, null_mut(), 0), OK);

        let (t, state, u) = (0.37, [0.4, -1.2, 0.3, 2.5], 0.08);
        assert_eq!((f.set_time)(c, t), OK);
        assert_eq!((f.set_states)(c, state.as_ptr(), 4), OK);
        assert_eq!((a.set_real)(c, &vr(&info, "u"), 1, &u), OK);
        assert_eq!((f.get_derivatives)(c, dx.as_mut_ptr(), 4), OK);
        let want = reference_derivatives(t, state, u);
        for (d, w) in dx.iter().zip(want) {
            assert!(
                (d - w).abs() <= 1e-12 * w.abs().max(1.0),
                "{dx:?} vs {want:?}"
            );
        }
        // the derivative variables and M(t) read through fmi2GetReal agree
        let vrs: Vec<Vr> = ["der(x[2])", "M", "x[3]"]
            .iter()
            .map(|n| vr(&info, n))
            .collect();
        let mut got = [0.0; 3];
        assert_eq!((a.get_real)(c, vrs.as_ptr(), 3, got.as_mut_ptr()), OK);
        assert_eq!(got[0], dx[1]);
        let m = 0.2687 + 0.15 * (3.0 * std::f64::consts::PI * t).sin();
        assert!((got[1] - m).abs() < 1e-15);
        assert_eq!(got[2], state[2]);
        assert_eq!((f.get_states)(c, x.as_mut_ptr(), 4), OK);
        assert_eq!(x, state);
        let mut nominal = [0.0; 4];
        assert_eq!((f.get_nominals)(c, nominal.as_mut_ptr(), 4), OK);
        assert_eq!(nominal, [1.0; 4]);
        let (mut enter, mut stop) = (7, 7);
        assert_eq!((f.completed_step)(c, 1, &mut enter, &mut stop), OK);
        assert_eq!((enter, stop), (0, 0));
        assert_eq!((f.enter_event_mode)(c), OK);
        assert_eq!((a.terminate)(c), OK);
        (a.free_instance)(c);
    }
}

#[test]
fn illegal_model_exchange_calls_are_refused_and_logged() {
    let (info, f) = (plant(), me());
    let log = Collector::new();
    let c = instantiate(&info, &log);
    let a = api();
    let mut dx = [0.0; 4];
    let x = [0.1; 4];
    unsafe {
        // states set before initialization, wrong nx, a CS call on an ME instance
        assert_eq!((f.set_states)(c, x.as_ptr(), 4), ERROR);
        assert!(
            log.contains("illegal call sequence: fmi2SetContinuousStates in state instantiated")
        );
        assert_eq!((a.reset)(c), OK);
        assert_eq!((a.enter_initialization_mode)(c), OK);
        assert_eq!((a.exit_initialization_mode)(c), OK);
        assert_eq!((a.do_step)(c, 0.0, 1e-3, 1), ERROR);
        assert!(log.contains("illegal call sequence: fmi2DoStep in state eventMode"));
        assert_eq!((a.reset)(c), OK);
        assert_eq!((a.enter_initialization_mode)(c), OK);
        assert_eq!((a.exit_initialization_mode)(c), OK);
        assert_eq!((f.enter_continuous)(c), OK);
        assert_eq!((f.get_derivatives)(c, dx.as_mut_ptr(), 3), ERROR);
        assert!(log.contains("nx = 3, but this model has 4 continuous states"));
        assert_eq!((a.reset)(c), OK);
        assert_eq!((a.enter_initialization_mode)(c), OK);
        assert_eq!((a.exit_initialization_mode)(c), OK);
        assert_eq!((f.enter_continuous)(c), OK);
        let bad = [0.1, f64::NAN, 0.0, 0.0];
        assert_eq!((f.set_states)(c, bad.as_ptr(), 4), ERROR);
        assert!(log.contains("x[2] = NaN is not finite"));
        assert_eq!((a.reset)(c), OK);
        assert_eq!((a.enter_initialization_mode)(c), OK);
        assert_eq!((a.exit_initialization_mode)(c), OK);
        assert_eq!((f.enter_continuous)(c), OK);
        // a parameter cannot change in continuous-time mode, an input can
        let k = 40.0;
        assert_eq!((a.set_real)(c, &vr(&info, "k"), 1, &k), ERROR);
        assert!(log.contains("only inputs can be set in continuous-time mode"));
        assert_eq!((a.reset)(c), OK);
        assert_eq!((a.enter_initialization_mode)(c), OK);
        assert_eq!((a.exit_initialization_mode)(c), OK);
        assert_eq!((f.new_discrete_states)(c, null_mut()), ERROR);
        assert_eq!((a.reset)(c), OK);
        assert_eq!((f.get_event_indicators)(c, dx.as_mut_ptr(), 1), ERROR);
        (a.free_instance)(c);
    }
}

#[test]
fn fmu_state_round_trip_in_continuous_time_mode() {
    let (info, f) = (plant(), me());
    let log = Collector::new();
    let c = instantiate(&info, &log);
    let a = api();
    let x = [0.2, 0.1, -0.3, 0.5];
    let mut back = [0.0; 4];
    let mut s: FmuState = null_mut();
    unsafe {
        assert_eq!((a.enter_initialization_mode)(c), OK);
        assert_eq!((a.exit_initialization_mode)(c), OK);
        assert_eq!((f.enter_continuous)(c), OK);
        assert_eq!((f.set_time)(c, 0.5), OK);
        assert_eq!((f.set_states)(c, x.as_ptr(), 4), OK);
        assert_eq!((a.get_fmu_state)(c, &mut s), OK);
        let other = [9.0; 4];
        assert_eq!((f.set_states)(c, other.as_ptr(), 4), OK);
        assert_eq!((a.set_fmu_state)(c, s), OK);
        assert_eq!((f.get_states)(c, back.as_mut_ptr(), 4), OK);
        assert_eq!(back, x);
        assert_eq!((f.set_states)(c, back.as_ptr(), 4), OK);
        assert_eq!((a.free_fmu_state)(c, &mut s), OK);
        (a.free_instance)(c);
    }
    // A Co-Simulation instance refuses a state saved in continuous-time mode.
    let fmu = Fmu::new(&info, "cs", false);
    fmu.initialize();
    let me_c = instantiate(&info, &log);
    unsafe {
        assert_eq!((a.enter_initialization_mode)(me_c), OK);
        assert_eq!((a.exit_initialization_mode)(me_c), OK);
        assert_eq!((a.get_fmu_state)(me_c, &mut s), OK);
        let size = &mut 0usize;
        assert_eq!((a.serialized_fmu_state_size)(me_c, s, size), OK);
        let mut bytes = vec![0 as Byte; *size];
        assert_eq!(
            (a.serialize_fmu_state)(me_c, s, bytes.as_mut_ptr(), *size),
            OK
        );
        let mut cs_state: FmuState = null_mut();
        assert_eq!(
            (a.deserialize_fmu_state)(fmu.c, bytes.as_ptr(), *size, &mut cs_state),
            OK
        );
        assert_eq!((a.set_fmu_state)(fmu.c, cs_state), ERROR);
        assert!(fmu.log.contains("belongs to the other interface type"));
        assert_eq!((a.free_fmu_state)(me_c, &mut s), OK);
        (a.free_instance)(me_c);
    }
}

#[test]
fn model_exchange_calls_on_a_co_simulation_instance_are_refused() {
    let (info, f) = (plant(), me());
    let fmu = Fmu::new(&info, "cs", false);
    let mut dx = [0.0; 4];
    assert_eq!(fmu.enter_init(), OK);
    // initialization mode is in fmi2GetDerivatives' mask, but this is a CS instance
    assert_eq!(
        unsafe { (f.get_derivatives)(fmu.c, dx.as_mut_ptr(), 4) },
        ERROR
    );
    assert!(fmu
        .log
        .contains("a Model Exchange function, but this instance is Co-Simulation"));
}

/// The pendulums' derivatives through fmi2GetDerivatives, with parameters set away from their
/// defaults, against their equations written out here (docs/plants.md):
/// Pendulum      J q'' = u - b q' - m g l sin q;
/// MotorPendulum La i' = v - Ra i - Kt q',  J q'' = Kt i - b q' - m g l sin q.
#[test]
fn pendulum_derivatives_follow_their_equations() {
    let (f, a) = (me(), api());
    let (j, b, m, g, l, ra, la, kt) = (0.011, 0.05, 0.31, 9.7, 0.21, 1.5, 0.003, 0.3);
    for name in ["Pendulum", "MotorPendulum"] {
        let info = models().into_iter().find(|m| m.name() == name).expect(name);
        let motor = name == "MotorPendulum";
        let nx = if motor { 3 } else { 2 };
        let mut params = vec![("J", j), ("b", b), ("m", m), ("g", g), ("l", l)];
        if motor {
            params.extend([("Ra", ra), ("La", la), ("Kt", kt)]);
        }
        let log = Collector::new();
        let c = instantiate(&info, &log);
        assert!(!c.is_null(), "{name}: {:?}", log.messages());
        let input = vr(&info, if motor { "v" } else { "u" });
        let mut info_out = EventInfo::default();
        unsafe {
            assert_eq!((a.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!((a.enter_initialization_mode)(c), OK);
            for (p, value) in &params {
                assert_eq!((a.set_real)(c, &vr(&info, p), 1, value), OK, "{name}.{p}");
            }
            assert_eq!((a.exit_initialization_mode)(c), OK);
            assert_eq!((f.new_discrete_states)(c, &mut info_out), OK);
            assert_eq!((f.enter_continuous)(c), OK);
            for (state, input_value) in [([0.7, -1.3, 0.4], 0.2), ([-2.9, 4.0, -1.1], -3.0)] {
                assert_eq!((f.set_time)(c, 0.25), OK);
                assert_eq!((f.set_states)(c, state.as_ptr(), nx), OK);
                assert_eq!((a.set_real)(c, &input, 1, &input_value), OK);
                let mut dx = [0.0; 3];
                assert_eq!((f.get_derivatives)(c, dx.as_mut_ptr(), nx), OK);
                let [q, w, i] = state;
                let want = if motor {
                    [
                        w,
                        (kt * i - b * w - m * g * l * q.sin()) / j,
                        (input_value - ra * i - kt * w) / la,
                    ]
                } else {
                    [w, (input_value - b * w - m * g * l * q.sin()) / j, 0.0]
                };
                for k in 0..nx {
                    assert!(
                        (dx[k] - want[k]).abs() <= 1e-12 * want[k].abs().max(1.0),
                        "{name}: {dx:?} vs {want:?}"
                    );
                }
                // the derivative variables read through fmi2GetReal are the same numbers
                let der = vr(&info, &format!("der(x[{nx}])"));
                let mut got = 0.0;
                assert_eq!((a.get_real)(c, &der, 1, &mut got), OK);
                assert_eq!(got, dx[nx - 1]);
            }
            assert_eq!((a.terminate)(c), OK);
            (a.free_instance)(c);
        }
    }
}
