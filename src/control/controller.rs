//! The sampled adaptive TS-fuzzy MRAC: PDC law (Eq. 11) with gains adapted by Eq. 23 in the
//! link-side coordinates of docs/formulation.md §4–§7. Everything constant is computed
//! in `new`, so `step` does arithmetic only (no allocation, no fallible calls).

use super::adaptation::AdaptiveLaw;
use super::config::{ControllerConfig, Estimator};
use super::differentiator::link_coordinates;
use super::estimator::{Eso, EsoDesign};
use super::fuzzy::RuleBase;
use super::inertia_id::InertiaId;
use super::joint_observer::{SideDesign, SideObserver};
use super::lyapunov::{scaled_solution, unit_solution, Mat4};
use super::reference::{advance_foh, companion_coefficients, reference_input};
use super::state::ControllerState;
use super::stiffness_id::{FrictionDesign, StiffnessId};
use super::trajectory::Trajectory;
use super::MAX_RULES;

/// Outputs of one controller step, all at the sample instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerOutput {
    /// Torque to hold over the step (N·m), after saturation.
    pub u: f64,
    /// Link tracking error x1 − x_m1 (rad).
    pub e1: f64,
    /// Tracking part eᵀPe of the Lyapunov function.
    pub v: f64,
    /// Link-side coordinates used by the law.
    pub z: [f64; 4],
    /// Lumped-disturbance estimate f̂ of the ESO (0 with the differencing estimator).
    pub f_hat: f64,
    /// Stiffness estimate in use (N·m/rad): identified with the encoder estimator, else k̂.
    pub k_estimate: f64,
    /// Link and rotor inertia estimates in use (kg·m²): identified with the encoder estimator,
    /// else Î, Ĵ.
    pub inertia_estimates: (f64, f64),
    /// Coulomb friction estimate of the motor in use (N·m): identified with the encoder
    /// estimator, else 0.
    pub coulomb_estimate: f64,
    /// Weight σ ∈ [0, 1] of the fast link-side lumped terms in the torque: 1 while the
    /// reference moves or rests away from the hanging position, 0 at rest there (encoder
    /// estimator; 1 with the others).
    pub lumped_weight: f64,
}

/// Adaptive TS-fuzzy model-reference controller.
///
/// The state is double-buffered: a sample computes its new state into the buffer that is not
/// the current one and an accepted sample makes it current by flipping a flag, where copying
/// the 832-byte state into a local and back at the commit cost two copies per sample (and the
/// commit's wide loads waited for the narrow stores of the sample just computed). The words a
/// sample does not compute are carried over from the current state (`Design::carry_over`).
#[derive(Clone, Debug)]
pub struct Controller {
    design: Design,
    /// Current: the matching gains of the latest accepted sample with identification, which
    /// the next sample needs again as its previous ones (recomputed whenever the state is not
    /// that sample's); the other buffer: where the next sample computes its own.
    matching: DoubleBuffer<Option<Matching>>,
    /// The current state and the buffer the next sample is computed in.
    states: DoubleBuffer<ControllerState>,
}

/// Two values of a type, one of them current: a new value is computed into the other one and
/// made current by flipping a flag instead of being copied.
#[derive(Clone, Debug)]
struct DoubleBuffer<T> {
    buffers: [T; 2],
    /// Whether `buffers[1]` is the current one.
    second: bool,
}

impl<T> DoubleBuffer<T> {
    fn new(current: T, other: T) -> Self {
        Self {
            buffers: [current, other],
            second: false,
        }
    }

    #[inline]
    fn current(&self) -> &T {
        if self.second {
            &self.buffers[1]
        } else {
            &self.buffers[0]
        }
    }

    #[inline]
    fn current_mut(&mut self) -> &mut T {
        if self.second {
            &mut self.buffers[1]
        } else {
            &mut self.buffers[0]
        }
    }

    /// The current value and the other buffer.
    #[inline]
    fn split(&mut self) -> (&T, &mut T) {
        let [a, b] = &mut self.buffers;
        if self.second {
            (b, a)
        } else {
            (a, b)
        }
    }

    /// The other buffer becomes the current one.
    #[inline]
    fn flip(&mut self) {
        self.second = !self.second;
    }
}

/// Everything a sample reads and does not change: the design computed in `new` (and the tuning
/// `retune` changes between samples).
#[derive(Clone, Debug)]
struct Design {
    config: ControllerConfig,
    rules: RuleBase,
    /// Companion coefficients c of the reference model.
    c: [f64; 4],
    /// P of the scaled reference model.
    p: Mat4,
    /// B_mᵀP, the last row of P.
    pb: [f64; 4],
    law: AdaptiveLaw,
    eso: Eso,
    /// b0 of the ESO: the disturbance compensation divides f̂ by it.
    eso_input_gain: f64,
    k0: [[f64; 4]; MAX_RULES],
    l0: [f64; MAX_RULES],
    /// Encoder estimator: the two sides of the joint and the stiffness identifier.
    link_obs: SideObserver,
    motor_obs: SideObserver,
    identifier: StiffnessId,
    /// Spring-band identifier of κ = k/I and of J (docs/formulation.md §7d).
    inertia_id: InertiaId,
    /// [IMin, IMax] and [JMin, JMax] (kg·m²): the projection of the identified inertias.
    inertia_bounds: (f64, f64),
    rotor_bounds: (f64, f64),
    /// Per-sample factor e^(−ωc h) of the low-pass on the motor-side lumped term.
    motor_lowpass: f64,
    /// Per-sample factor e^(−ωs h) of the low-pass giving the slow link-side lumped term.
    static_lowpass: f64,
    /// 1/`standstillBand` (0 when the band is 0: the weight is always 1).
    inv_standstill_band: f64,
    /// Per rule g_j·M̂ĝL̂/Î, the gravity rate of the rule rows.
    rule_gravity: [f64; MAX_RULES],
    /// M̂ĝL̂ (N·m), the nominal gravity torque per unit sin q1.
    mgl: f64,
    /// Per rule, an earlier rule with the same gravity rate (bit for bit), whose matching gains
    /// it shares.
    same_rule: [Option<usize>; MAX_RULES],
}

/// Matching gains K_j, L_j of the rule rows for one stiffness and pair of inertias, with b and
/// the inertias, and the words of the state they were computed from.
#[derive(Clone, Copy, Debug)]
struct Matching {
    /// Bits of k̂, κ̂ and Ĵ of a started state (all the inertias in use depend on).
    key: [u64; 3],
    /// The reciprocals 1/I, 1/J of the link and rotor inertias in use.
    inv_inertias: (f64, f64),
    /// 1/b = IJ/k.
    inv_b: f64,
    k: [[f64; 4]; MAX_RULES],
    l: [f64; MAX_RULES],
}

impl Matching {
    fn key_of(s: &ControllerState) -> [u64; 3] {
        [
            s.id.k_hat.to_bits(),
            s.inertia.kappa.to_bits(),
            s.inertia.j_hat.to_bits(),
        ]
    }

    /// Whether these are the gains of `key`, word by word: a comparison of the whole array
    /// loads the key just stored word by word as one wide word, which waits for the stores.
    #[inline]
    fn is_for(&self, key: &[u64; 3]) -> bool {
        (self.key[0] ^ key[0]) | (self.key[1] ^ key[1]) | (self.key[2] ^ key[2]) == 0
    }
}

impl Controller {
    /// Validate the configuration, solve the Lyapunov equation and precompute the initial gains.
    pub fn new(config: ControllerConfig) -> Result<Self, String> {
        let design = Design::new(config)?;
        let state = ControllerState::initial(design.k0, design.l0);
        Ok(Self {
            design,
            matching: DoubleBuffer::new(None, None),
            states: DoubleBuffer::new(state, state),
        })
    }

    /// Change the tuning (adaptation on/off, γ̄, σ, normalisation, torque limit, disturbance
    /// compensation) in the middle of a run, keeping gains, reference model and estimator. The
    /// design fields (rule base, ω0, Q1, nominal plant, Ω, estimator and its design, sample
    /// period) define the initial gains, P and the observer, so they may not change here.
    pub fn retune(&mut self, config: ControllerConfig) -> Result<(), String> {
        self.design.retune(config)
    }

    /// The current state (what the FMI layers snapshot and serialise).
    #[inline]
    pub fn state(&self) -> &ControllerState {
        self.states.current()
    }

    /// The current state, to restore or change it: the next sample starts from it.
    #[inline]
    pub fn state_mut(&mut self) -> &mut ControllerState {
        self.states.current_mut()
    }

    /// The configuration the controller was built from.
    pub fn config(&self) -> &ControllerConfig {
        &self.design.config
    }

    /// Number of rules of the selected rule base.
    pub fn n_rules(&self) -> usize {
        self.design.rules.n_rules()
    }

    /// K_j(0), L_j(0): the nominal matching gains.
    pub fn initial_gains(&self) -> ([[f64; 4]; MAX_RULES], [f64; MAX_RULES]) {
        (self.design.k0, self.design.l0)
    }

    /// Companion coefficients c of the reference model.
    pub fn reference_coefficients(&self) -> [f64; 4] {
        self.design.c
    }

    /// B_mᵀP, the weight of the error in the adaptive law.
    pub fn error_weight(&self) -> [f64; 4] {
        self.design.pb
    }

    /// The scaled adaptive law in use (also when adaptation is off).
    pub fn adaptive_law(&self) -> &AdaptiveLaw {
        &self.design.law
    }

    /// Rule weights m_j(x1).
    pub fn weights(&self, x1: f64) -> [f64; MAX_RULES] {
        self.design.rules.weights(x1)
    }

    /// Gains back to their initial values; the next `step` is the first sample of a run.
    pub fn reset(&mut self) {
        *self.state_mut() = ControllerState::initial(self.design.k0, self.design.l0);
    }

    /// The reference-model state a run starts from: on the trajectory, or (referenceFromPlant)
    /// at the measured link angle and velocity, so e(0) = 0.
    pub fn initial_reference(&self, x: &[f64; 4], qd: &[f64; 5]) -> [f64; 4] {
        self.design.initial_reference(x, qd)
    }

    /// eᵀPe.
    pub fn tracking_energy(&self, e: &[f64; 4]) -> f64 {
        self.design.tracking_energy(e)
    }

    /// Weight σ of the fast link-side lumped terms in the torque (see `Design::lumped_weight`):
    /// min(1, ρ/`standstillBand`), 1 with the other estimators or a band of 0.
    pub fn lumped_weight(&self, qd: &[f64; 5], xm: &[f64; 4]) -> f64 {
        self.design.lumped_weight(qd, xm)
    }

    /// One sample at period h > 0 (the caller's responsibility; with the ESO, h is the design
    /// period it was discretised at): estimate z from the measurement x, advance the reference
    /// model to this sample, compute the torque for the interval that follows, adapt.
    /// The first sample after `reset` primes the estimator and the reference model from x and qd.
    pub fn step(&mut self, x: &[f64; 4], qd: &[f64; 5], h: f64) -> ControllerOutput {
        self.step_if(x, qd, h, |_, _| true).0
    }

    /// [`step`](Self::step), keeping the new state only if `accept(output, new state)` says so:
    /// otherwise the state stays what it was, as if the sample had not been taken (the FMI layer
    /// refuses a non-finite sample this way). Returns the output and whether it was accepted.
    /// The new state (and matching gains) are computed in the other buffers; accepting them
    /// makes those current.
    #[inline]
    pub fn step_if(
        &mut self,
        x: &[f64; 4],
        qd: &[f64; 5],
        h: f64,
        accept: impl FnOnce(&ControllerOutput, &ControllerState) -> bool,
    ) -> (ControllerOutput, bool) {
        let (st, next) = self.states.split();
        let (cache, spare) = self.matching.split();
        let (out, identified) = self
            .design
            .sample((st, next), (cache.as_ref(), spare), x, qd, h);
        let accepted = accept(&out, next);
        if accepted {
            self.states.flip();
            if identified {
                self.matching.flip();
            }
        }
        (out, accepted)
    }

    /// The stiffness estimate in use (the designer's k̂ when nothing is identified).
    pub fn stiffness_estimate(&self) -> f64 {
        if self.design.config.estimator == Estimator::Encoders && self.state().started {
            self.state().id.k_hat
        } else {
            self.design.config.nominal.stiffness
        }
    }

    /// The motor's Coulomb friction estimate in use (0 when not identified).
    pub fn coulomb_estimate(&self) -> f64 {
        if self.design.config.estimator == Estimator::Encoders && self.state().started {
            self.state().id.tau_c
        } else {
            0.0
        }
    }

    /// The link and rotor inertia estimates in use (the designer's Î, Ĵ when not identified).
    pub fn inertia_estimates(&self) -> (f64, f64) {
        self.design.inertias(self.state())
    }

    /// NaN in every word of the buffer the next sample is computed in (tests: a word the sample
    /// reads before writing it would show).
    #[cfg(test)]
    pub(crate) fn poison_spare(&mut self) {
        *self.states.split().1 = ControllerState::read_unchecked(&[f64::NAN; ControllerState::LEN]);
    }
}

impl Design {
    /// Validate the configuration, solve the Lyapunov equation and precompute the initial gains.
    fn new(config: ControllerConfig) -> Result<Self, String> {
        config.validate()?;
        let rules = RuleBase::new(config.fuzzy_model, config.omega_sector);
        let w = config.omega0;
        let c = companion_coefficients(w);
        let p1 = unit_solution(&config.q1_diag)?;
        let p = scaled_solution(&p1, w);
        let pb = [
            p1[(3, 0)],
            p1[(3, 1)] / w,
            p1[(3, 2)] / (w * w),
            p1[(3, 3)] / (w * w * w),
        ];
        let (k0, l0) = matching_gains(&config, &rules, &c);
        let b_hat = config.nominal.input_gain();
        let law = AdaptiveLaw::new(config.gamma_bar, w, b_hat, config.sigma, config.normalized)
            .with_rules(rules.n_rules());
        let (eso, eso_input_gain) = build_observer(&config, &rules)?;
        let (link_obs, motor_obs) = build_side_observers(&config)?;
        let n = &config.nominal;
        let identifier = StiffnessId::new(
            config.identification_bandwidth,
            config.identification_memory,
            config.sample_period,
            (config.k_min, config.k_max),
            n.rotor_inertia,
            FrictionDesign {
                identify: config.identify_friction,
                tc_max: config.tau_coulomb_max,
                velocity: config.coulomb_velocity_hat,
            },
        );
        let inertia_bounds = (config.i_min, config.i_max);
        let rotor_bounds = (config.j_min, config.j_max);
        let inertia_id = InertiaId::new(
            SPRING_BAND.0 * n.spring_mode(),
            SPRING_BAND.1 * n.spring_mode(),
            INERTIA_MEMORY_FACTOR * config.identification_memory,
            config.sample_period,
            (config.k_min / config.i_max, config.k_max / config.i_min),
            n.link_inertia.clamp(config.i_min, config.i_max),
        );
        let motor_lowpass = (-MOTOR_COMPENSATION_BANDWIDTH * w * config.sample_period).exp();
        let static_lowpass = (-LINK_STATIC_BANDWIDTH * w * config.sample_period).exp();
        let inv_standstill_band = if config.standstill_band > 0.0 {
            1.0 / config.standstill_band
        } else {
            0.0
        };
        let mut rule_gravity = [0.0; MAX_RULES];
        for (g, s) in rule_gravity.iter_mut().zip(rules.slopes()) {
            *g = s * n.gravity_rate();
        }
        let mgl = n.mass * n.gravity * n.length;
        let mut same_rule = [None; MAX_RULES];
        for (j, same) in same_rule.iter_mut().enumerate() {
            *same = (0..j).find(|&p| rule_gravity[p].to_bits() == rule_gravity[j].to_bits());
        }
        Ok(Self {
            mgl,
            same_rule,
            link_obs,
            motor_obs,
            identifier,
            inertia_id,
            inertia_bounds,
            rotor_bounds,
            motor_lowpass,
            static_lowpass,
            inv_standstill_band,
            rule_gravity,
            config,
            rules,
            c,
            p,
            pb,
            law,
            eso,
            eso_input_gain,
            k0,
            l0,
        })
    }

    /// Change the tuning (adaptation on/off, γ̄, σ, normalisation, torque limit, disturbance
    /// compensation) in the middle of a run, keeping gains, reference model and estimator. The
    /// design fields (rule base, ω0, Q1, nominal plant, Ω, estimator and its design, sample
    /// period) define the initial gains, P and the observer, so they may not change here.
    fn retune(&mut self, config: ControllerConfig) -> Result<(), String> {
        let c = &self.config;
        let same_design = config.fuzzy_model == c.fuzzy_model
            && config.omega0 == c.omega0
            && config.q1_diag == c.q1_diag
            && config.nominal == c.nominal
            && config.omega_sector == c.omega_sector
            && config.estimator == c.estimator
            && config.eso_bandwidth == c.eso_bandwidth
            && config.eso_stiffness == c.eso_stiffness
            && config.sample_period == c.sample_period
            && config.reference_from_plant == c.reference_from_plant
            && config.observer_bandwidth == c.observer_bandwidth
            && config.use_tachometers == c.use_tachometers
            && config.tachometer_noise == c.tachometer_noise
            && config.angle_noise == c.angle_noise
            && config.identify_stiffness == c.identify_stiffness
            && config.k_min == c.k_min
            && config.k_max == c.k_max
            && config.identification_bandwidth == c.identification_bandwidth
            && config.identification_memory == c.identification_memory
            && config.identify_inertias == c.identify_inertias
            && config.i_min == c.i_min
            && config.i_max == c.i_max
            && config.j_min == c.j_min
            && config.j_max == c.j_max
            && config.startup_time == c.startup_time
            && config.identify_friction == c.identify_friction
            && config.tau_coulomb_max == c.tau_coulomb_max
            && config.coulomb_velocity_hat == c.coulomb_velocity_hat;
        if !same_design {
            return Err(
                "only adaptive, gammaBar, sigma, normalized, uMax and disturbanceCompensation can change during a run"
                    .into(),
            );
        }
        config.validate()?;
        self.law = AdaptiveLaw::new(
            config.gamma_bar,
            config.omega0,
            config.nominal.input_gain(),
            config.sigma,
            config.normalized,
        )
        .with_rules(self.rules.n_rules());
        self.config = config;
        Ok(())
    }

    /// The reference-model state a run starts from: on the trajectory, or (referenceFromPlant)
    /// at the measured link angle and velocity, so e(0) = 0.
    fn initial_reference(&self, x: &[f64; 4], qd: &[f64; 5]) -> [f64; 4] {
        if self.config.reference_from_plant {
            [x[0], x[1], 0.0, 0.0]
        } else {
            [qd[0], qd[1], qd[2], qd[3]]
        }
    }

    /// eᵀPe.
    #[inline]
    fn tracking_energy(&self, e: &[f64; 4]) -> f64 {
        let mut v = 0.0;
        for i in 0..4 {
            for j in 0..4 {
                v += e[i] * self.p[(i, j)] * e[j];
            }
        }
        v
    }

    fn identifying(&self) -> bool {
        self.config.estimator == Estimator::Encoders
            && self.config.identify_stiffness
            && self.config.adaptive
    }

    /// One sample (see [`Controller::step`]) from the current state `st` into `next`, the other
    /// buffer, whose words are not read before they are written; `cache` holds the matching
    /// gains of the latest accepted sample with identification, and with identification this
    /// sample's are computed into `spare`. Returns the output and whether it identified.
    #[inline(always)]
    fn sample(
        &self,
        (st, next): (&ControllerState, &mut ControllerState),
        (cache, spare): (Option<&Matching>, &mut Option<Matching>),
        x: &[f64; 4],
        qd: &[f64; 5],
        h: f64,
    ) -> (ControllerOutput, bool) {
        self.carry_over(st, next);
        // The offset and the run time are kept in locals and read from there, not back from
        // `next` right after they are stored.
        let (blend_offset, run_time) = if !st.started {
            let offset = if self.config.startup_time > 0.0 {
                x[0] - qd[0]
            } else {
                0.0
            };
            (offset, 0.0)
        } else {
            (st.blend_offset, st.run_time + h)
        };
        next.blend_offset = blend_offset;
        next.run_time = run_time;
        let qd = self.blended(qd, blend_offset, run_time);
        let r = reference_input(&self.c, &qd);
        let encoders = self.config.estimator == Estimator::Encoders;
        // With the encoder estimator sin q1 enters the EFM's weights, the link observer's known
        // acceleration and the sector-error torque: computed once (the same value each time).
        let sin_q1 = encoders.then(|| x[0].sin());
        let m = match sin_q1 {
            Some(s1) => self.rules.weights_with_sin(x[0], s1),
            None => self.rules.weights(x[0]),
        };
        // The previous sample's matching gains and inertias, which the gains move from: the
        // cached ones when they were computed from this state's k̂, κ̂ and Ĵ, else computed.
        let computed_previous;
        let previous: Option<&Matching> = if self.identifying() && st.started {
            let key = Matching::key_of(st);
            match cache {
                Some(m) if m.is_for(&key) => Some(m),
                _ => {
                    computed_previous = Matching {
                        key,
                        ..self.matching_for(st.id.k_hat, self.inertias(st))
                    };
                    Some(&computed_previous)
                }
            }
        } else {
            None
        };
        next.xm = if !st.started {
            self.initial_reference(x, &qd)
        } else {
            advance_foh(&self.c, &st.xm, st.r_prev, r, h)
        };
        let sigma = self.lumped_weight(&qd, &next.xm);
        let z = if !st.started {
            next.xi = [x[0], x[1], 0.0, 0.0, 0.0, 0.0];
            next.started = true;
            match self.config.estimator {
                Estimator::Encoders => self.prime_encoders(next, x),
                _ => [x[0], x[1], 0.0, 0.0],
            }
        } else {
            match self.config.estimator {
                Estimator::Eso => {
                    next.xi = self.eso.update(&st.xi, st.u_prev, x[0], &m);
                    [x[0], next.xi[1], next.xi[2], next.xi[3]]
                }
                Estimator::Differences => link_coordinates(x, st.x2_prev, st.z3_prev, h),
                Estimator::Encoders => {
                    let used = previous.map_or_else(
                        || {
                            let (i, j) = self.inertias(st);
                            (1.0 / i, 1.0 / j)
                        },
                        |p| p.inv_inertias,
                    );
                    let s1 = sin_q1.unwrap_or_else(|| x[0].sin());
                    self.encoder_coordinates(st, next, x, used, s1, sigma)
                }
            }
        };
        // The inertias in use after this sample's identification, once for the whole step.
        let inertias = self.inertias(next);
        // With an identified stiffness the gains move with the matching gains of k̂; the direct
        // adaptation acts on top of them and leaks toward them.
        // Identified inertias enter the matching gains the same way (certainty equivalence).
        let identified = self.identifying();
        let matching: Option<&Matching> = if identified {
            *spare = Some(Matching {
                key: Matching::key_of(next),
                ..self.matching_for(next.id.k_hat, inertias)
            });
            spare.as_ref()
        } else {
            None
        };
        let inv_j = matching.map_or_else(|| 1.0 / inertias.1, |g| g.inv_inertias.1);
        let f_hat = match self.config.estimator {
            Estimator::Eso => next.xi[4],
            Estimator::Differences => 0.0,
            // q⁗1 carries (k/J)·d1 + d̈1 + (k/I)·d2 beyond the rule rows (docs/formulation.md §7e).
            Estimator::Encoders => {
                // The link side in full; of the motor-side term d2 (the rotor-inertia error as a
                // fraction of u itself) only the slow part, below (docs/formulation.md §7e).
                let fast = next.id.k_hat * next.link[2] * inv_j + next.link[4];
                if sigma < 1.0 {
                    // At standstill only the slow part of d1 is compensated (§7h).
                    sigma * fast + (1.0 - sigma) * next.id.k_hat * next.link_static * inv_j
                } else {
                    fast
                }
            }
        };
        let e = [
            z[0] - next.xm[0],
            z[1] - next.xm[1],
            z[2] - next.xm[2],
            z[3] - next.xm[3],
        ];
        let n = self.rules.n_rules();
        let (km, lm) = match (matching, previous) {
            (Some(new), Some(old)) => {
                for j in 0..n {
                    for i in 0..4 {
                        next.k[j][i] += new.k[j][i] - old.k[j][i];
                    }
                    next.l[j] += new.l[j] - old.l[j];
                }
                (&new.k, &new.l)
            }
            (Some(new), None) => (&new.k, &new.l),
            _ => (&self.k0, &self.l0),
        };
        let mut u_free = pdc_torque(&m, &next.k, &next.l, &z, r, n);
        // The encoder estimator's design includes the compensation of its lumped terms.
        if self.config.disturbance_compensation || encoders {
            u_free -= match self.config.estimator {
                Estimator::Encoders => {
                    f_hat
                        * matching.map_or_else(
                            || 1.0 / input_gain_for(next.id.k_hat, inertias),
                            |g| g.inv_b,
                        )
                }
                _ => f_hat / self.eso_input_gain,
            };
        }
        if encoders {
            let s1 = sin_q1.unwrap_or_else(|| x[0].sin());
            u_free += self.sector_error_torque(x[0], s1, &m);
            // The slow part of the motor-side lumped term (friction, mostly) costs Ĵ·d2 of
            // torque; below the spring band, so the loop it closes around the rotor cannot reach
            // the spring mode (docs/formulation.md §7e).
            // The identified friction, at the observed motor velocity, is compensated directly:
            // the Coulomb part switches at a velocity reversal faster than the low-pass follows.
            // The low-pass then carries only what is left of d2 (docs/formulation.md §7e).
            let v2 = next.motor[1];
            let friction = next.id.tau_c * self.identifier.coulomb_shape(v2);
            let a = self.motor_lowpass;
            next.motor_compensation = if st.started {
                a * st.motor_compensation + (1.0 - a) * (next.motor[2] + friction * inv_j)
            } else {
                0.0
            };
            u_free += friction - inertias.1 * next.motor_compensation;
        }
        let u_max = self.config.u_max;
        let u = u_free.clamp(-u_max, u_max);

        // Anti-windup: a clamped sample says nothing about the gains' fitness.
        if self.config.adaptive && u_free.abs() <= u_max {
            let s: f64 = (0..4).map(|i| self.pb[i] * e[i]).sum();
            let d = self.law.rates(&m, s, &z, r, &next.k, &next.l, km, lm);
            for j in 0..n {
                for i in 0..4 {
                    next.k[j][i] += h * d.k[j][i];
                }
                next.l[j] += h * d.l[j];
            }
        }
        next.x2_prev = z[1];
        next.z3_prev = z[2];
        next.u_prev = u;
        next.r_prev = r;

        let out = ControllerOutput {
            u,
            e1: e[0],
            v: self.tracking_energy(&e),
            z,
            f_hat,
            k_estimate: if encoders {
                next.id.k_hat
            } else {
                self.config.nominal.stiffness
            },
            inertia_estimates: inertias,
            coulomb_estimate: next.id.tau_c,
            lumped_weight: sigma,
        };
        (out, identified)
    }

    /// The words of `next` that this sample does not compute, copied from the current state
    /// `st`, so that `next` ends as a copy of `st` with the sample's words written over it, as
    /// the copy of the whole state it replaces did. Every other word is written on every path of
    /// [`sample`](Self::sample): the reference model, the previous-sample words, the blend's
    /// offset and run time always; the ESO's state with the ESO; with the encoder estimator the
    /// two observers, the previous-sample words of β, δ and q2, both low-passes, and each
    /// identifier while it runs (`identifying`, `identifying_inertias`: the tuning can switch
    /// them between samples); the first sample primes all of the estimator's words. The gains
    /// are updated from `st`'s, copied here. A unit test (`double_buffer_reads_no_stale_word`)
    /// fills `next` with NaN before every sample and gets every output and state bit for bit.
    #[inline(always)]
    fn carry_over(&self, st: &ControllerState, next: &mut ControllerState) {
        next.k = st.k;
        next.l = st.l;
        next.started = st.started;
        if self.config.estimator != Estimator::Eso {
            next.xi = st.xi;
        }
        if self.config.estimator == Estimator::Encoders {
            if !self.identifying() {
                next.id = st.id;
            }
            if !self.identifying_inertias() {
                next.inertia = st.inertia;
            }
        } else {
            next.link = st.link;
            next.motor = st.motor;
            next.id = st.id;
            next.inertia = st.inertia;
            next.beta_prev = st.beta_prev;
            next.delta_prev = st.delta_prev;
            next.q2_prev = st.q2_prev;
            next.link_static = st.link_static;
            next.motor_compensation = st.motor_compensation;
        }
    }

    /// The trajectory the reference model follows: qd plus the start-up offset, removed along
    /// the C⁴ smooth step over `startup_time`, so a start far from qd asks for a gentle motion.
    #[inline]
    fn blended(&self, qd: &[f64; 5], offset: f64, t: f64) -> [f64; 5] {
        if offset == 0.0 {
            return *qd;
        }
        let s = Trajectory::SmoothStep {
            amp: 1.0,
            duration: self.config.startup_time,
        }
        .sample(t);
        [
            qd[0] + offset * (1.0 - s[0]),
            qd[1] - offset * s[1],
            qd[2] - offset * s[2],
            qd[3] - offset * s[3],
            qd[4] - offset * s[4],
        ]
    }

    /// M̂ĝL̂·(sin q1 − Σ m_j g_j q1): the nominal gravity torque the rule rows miss (0 for the
    /// EFM on its sector; the LFM's linearisation error, affine term included). It enters q⁗1
    /// as −b·Δτ, matched, so the torque adds it back.
    #[inline]
    fn sector_error_torque(&self, q1: f64, sin_q1: f64, m: &[f64; MAX_RULES]) -> f64 {
        let n = &self.config.nominal;
        let mut rule = 0.0;
        for (w, g) in m.iter().zip(self.rule_gravity).take(self.rules.n_rules()) {
            rule += w * g;
        }
        // rule_gravity holds g_j M̂ĝL̂/Î
        self.mgl * sin_q1 - rule * n.link_inertia * q1
    }

    fn identifying_inertias(&self) -> bool {
        self.identifying() && self.config.identify_inertias
    }

    /// The link and rotor inertias in use after the sample of `s`: k̂/κ̂ and Ĵ of the
    /// spring-band identifier within their bounds, or the designer's Î, Ĵ.
    #[inline]
    fn inertias(&self, s: &ControllerState) -> (f64, f64) {
        if self.identifying_inertias() && s.started {
            let (lo, hi) = self.inertia_bounds;
            (
                (s.id.k_hat / s.inertia.kappa).clamp(lo, hi),
                s.inertia.j_hat,
            )
        } else {
            let n = &self.config.nominal;
            (n.link_inertia, n.rotor_inertia)
        }
    }

    /// Matching gains K_j = (a_j + c)/b, L_j = 1/b of the rule rows with stiffness k and
    /// inertias (I, J): b = k/(IJ), the gravity rate M̂ĝL̂/I. (The key is left for the caller.)
    /// Two divisions, 1/(IJ) and IJ/k; the rest multiplies by them.
    #[inline]
    fn matching_for(&self, k: f64, (i, jr): (f64, f64)) -> Matching {
        let n = &self.config.nominal;
        let ij = i * jr;
        let inv_ij = 1.0 / ij;
        let inv_b = ij / k;
        let (inv_i, inv_j) = (jr * inv_ij, i * inv_ij);
        let (ki, kj) = (k * inv_i, k * inv_j);
        let g_scale = n.link_inertia * inv_i;
        // a_j[1] = a_j[3] = 0 in every rule (`rule_row`): K_j[1], K_j[3] and L_j are the same
        // for every j, computed once.
        let (k1, k3, l) = ((0.0 + self.c[1]) * inv_b, (0.0 + self.c[3]) * inv_b, inv_b);
        let mut km = [[0.0; 4]; MAX_RULES];
        let mut lm = [0.0; MAX_RULES];
        for j in 0..self.rules.n_rules() {
            // A rule with the gravity rate of an earlier one (the LFM's two outer rules) has its
            // row, the same arithmetic on the same numbers.
            km[j] = match self.same_rule[j] {
                Some(p) => km[p],
                None => {
                    let a = rule_row(self.rule_gravity[j] * g_scale, ki, kj);
                    [
                        (a[0] + self.c[0]) * inv_b,
                        k1,
                        (a[2] + self.c[2]) * inv_b,
                        k3,
                    ]
                }
            };
            lm[j] = l;
        }
        Matching {
            key: [0; 3],
            inv_inertias: (inv_i, inv_j),
            inv_b,
            k: km,
            l: lm,
        }
    }

    /// First sample of the encoder estimator: the arm is taken at rest in its measured pose
    /// (z3 = z4 = 0: the lumped link term cancels the known one), the identifier's filters at
    /// rest at the measured values.
    fn prime_encoders(&self, next: &mut ControllerState, x: &[f64; 4]) -> [f64; 4] {
        let n = &self.config.nominal;
        let k = self
            .config
            .nominal
            .stiffness
            .clamp(self.config.k_min, self.config.k_max);
        let delta = x[2] - x[0];
        let beta = (k * delta - n.mass * n.gravity * n.length * x[0].sin()) / n.link_inertia;
        next.link = [x[0], x[1], -beta, 0.0, 0.0, 0.0];
        next.motor = [x[2], x[3], 0.0, 0.0, 0.0, 0.0];
        next.id = self.identifier.start(k, x[2], delta, k * delta);
        let (i0, j0) = (
            n.link_inertia
                .clamp(self.inertia_bounds.0, self.inertia_bounds.1),
            n.rotor_inertia
                .clamp(self.rotor_bounds.0, self.rotor_bounds.1),
        );
        next.inertia = self.inertia_id.start(k / i0, x[0], delta, x[2], 0.0, j0);
        next.motor_compensation = 0.0;
        next.link_static = -beta;
        next.beta_prev = 0.0;
        next.delta_prev = delta;
        next.q2_prev = x[2];
        if self.identifying() {
            // the gains start at the matching gains of the (clipped) designer's k̂
            let Matching { k: km, l: lm, .. } = self.matching_for(k, self.inertias(next));
            let (k0, l0) = (self.k0, self.l0);
            for j in 0..self.rules.n_rules() {
                for i in 0..4 {
                    next.k[j][i] += km[j][i] - k0[j][i];
                }
                next.l[j] += lm[j] - l0[j];
            }
        }
        [x[0], x[1], 0.0, 0.0]
    }

    /// Encoder estimator, one sample: both observers with the known spring torque k̂δ, the
    /// identifier, then z = [q1, q̇1, β + d1, (k̂δ̇ − M̂ĝL̂ cos q1 q̇1)/Î + ḋ1]. `inv_inertias` are
    /// the reciprocals 1/Î, 1/Ĵ of those in use before this sample (`inertias(st)`), `s1` = sin q1,
    /// `sigma` the weight of the fast link-side lumped terms (§7h).
    #[inline]
    fn encoder_coordinates(
        &self,
        st: &ControllerState,
        next: &mut ControllerState,
        x: &[f64; 4],
        (inv_i, inv_j): (f64, f64),
        s1: f64,
        sigma: f64,
    ) -> [f64; 4] {
        let k = st.id.k_hat;
        let delta = x[2] - x[0];
        let c1 = x[0].cos();
        let mgl = self.mgl;
        // The observers divide by the inertias in use: a link inertia off by more than about
        // 10 % destabilises the spring mode (docs/formulation.md §7d), hence their identification.
        let kappa = k * inv_i;
        let beta = kappa * delta - mgl * s1 * inv_i;
        let beta_mean = if st.run_time == 0.0 && st.beta_prev == 0.0 {
            beta
        } else {
            0.5 * (st.beta_prev + beta)
        };
        self.link_obs
            .update_into(&st.link, beta_mean, x[0], x[1], &mut next.link);
        let delta_mean = 0.5 * (st.delta_prev + delta);
        let alpha = (st.u_prev - k * delta_mean) * inv_j;
        self.motor_obs
            .update_into(&st.motor, alpha, x[2], x[3], &mut next.motor);
        if self.identifying() {
            next.id = self.identifier.update(
                &st.id,
                0.5 * (st.q2_prev + x[2]),
                delta_mean,
                st.u_prev,
                x[2],
                0.5 * (st.motor[1] + next.motor[1]),
            );
            if self.config.identify_inertias {
                self.inertia_id.update_into(
                    &st.inertia,
                    &mut next.inertia,
                    [x[0], delta, x[2], st.u_prev],
                    next.id.k_hat,
                    self.rotor_bounds,
                );
            }
        }
        next.beta_prev = beta;
        next.delta_prev = delta;
        next.q2_prev = x[2];
        let a = self.static_lowpass;
        next.link_static = a * st.link_static + (1.0 - a) * next.link[2];
        let (l, mo) = (&next.link, &next.motor);
        let known_rate = kappa * (mo[1] - l[1]) - mgl * c1 * l[1] * inv_i;
        if sigma < 1.0 {
            // At standstill the fast lumped terms carry the encoders' rounding, not the arm:
            // only d1's slow part stays (§7h).
            let d1 = sigma * l[2] + (1.0 - sigma) * next.link_static;
            [x[0], l[1], beta + d1, known_rate + sigma * l[3]]
        } else {
            [x[0], l[1], beta + l[2], known_rate + l[3]]
        }
    }

    /// Weight σ of the fast link-side lumped terms (d̂1's fast part, ḋ̂1, d̈̂1) in the torque,
    /// from the reference alone (noise-free, so the weight never follows the encoders):
    /// σ = min(1, ρ/`standstillBand`), ρ the larger of |qd| + |q̇d|·1 s + |q̈d|·1 s² and the same of
    /// the reference model's state (which moves even when the master leaves the derivatives of qd
    /// at 0). At rest at the hanging position d1 has nothing left to estimate but rounding
    /// (docs/formulation.md §7h). Always 1 with the other estimators or a band of 0.
    #[inline]
    fn lumped_weight(&self, qd: &[f64; 5], xm: &[f64; 4]) -> f64 {
        if self.inv_standstill_band == 0.0 || self.config.estimator != Estimator::Encoders {
            return 1.0;
        }
        let reference = qd[0].abs() + qd[1].abs() + qd[2].abs();
        let model = xm[0].abs() + xm[1].abs() + xm[2].abs();
        (reference.max(model) * self.inv_standstill_band).min(1.0)
    }
}

/// The fastest natural frequency of q⁗ = a1·q + a3·q̈, i.e. the largest |s| with
/// s⁴ − a3 s² − a1 = 0: |s²| is |a3|/2 + √(a3² + 4a1)/2 for real roots in s², √|a1| otherwise.
fn fastest_mode(a1: f64, a3: f64) -> f64 {
    let r = a3 * a3 + 4.0 * a1;
    let s2 = if r >= 0.0 {
        0.5 * (a3.abs() + r.sqrt())
    } else {
        a1.abs().sqrt()
    };
    s2.sqrt()
}

/// The spring-band identifier's band edges as multiples of the nominal spring mode
/// √(k̂/Î + k̂/Ĵ) (50 and 150 rad/s on the default arm): a fourth-order high-pass below it keeps
/// the gravity, the mass variation and the trajectory out; a second-order low-pass above it keeps
/// the encoder rounding, doubly differentiated, from dominating (docs/formulation.md §7d).
const SPRING_BAND: (f64, f64) = (0.56, 1.7);

/// The inertias' forgetting time as a multiple of `identificationMemory` (10 s by default): the
/// spring band is excited by little more than the rounding, so it needs a longer memory than k.
const INERTIA_MEMORY_FACTOR: f64 = 5.0;

/// Bandwidth of the low-pass on the motor-side lumped term, as a multiple of ω0 (50 rad/s by
/// default): fast enough for friction and the mass variation, below the spring mode.
const MOTOR_COMPENSATION_BANDWIDTH: f64 = 1.25;

/// Bandwidth of the slow link-side lumped term, in units of ω0 (5 rad/s at ω0 = 40): far below
/// the spring band, where the encoders' rounding drives d̂1, and above the drift of a static load.
const LINK_STATIC_BANDWIDTH: f64 = 0.125;

/// b = k/(IJ).
#[inline]
fn input_gain_for(k: f64, (i, j): (f64, f64)) -> f64 {
    k / (i * j)
}

/// Largest (nominal mode)·(sample period) the observer design accepts; the default arm has
/// about 0.089 (its spring mode, 89 rad/s with k̂ = 28, at 1 ms).
const MAX_MODE_PERIOD: f64 = 1.0;

/// The ESO of the rule base (also built when the differencing estimator is selected, so a
/// design error surfaces at initialization whatever the choice): rows a_j of the nominal rules,
/// b0 = k_b/(ÎĴ).
fn build_observer(config: &ControllerConfig, rules: &RuleBase) -> Result<(Eso, f64), String> {
    let n = &config.nominal;
    let ki = n.stiffness / n.link_inertia;
    let kj = n.stiffness / n.rotor_inertia;
    let slopes = rules.slopes();
    let mut rows = [[0.0; 4]; MAX_RULES];
    for (row, g) in rows.iter_mut().zip(slopes).take(rules.n_rules()) {
        *row = rule_row(g * n.gravity_rate(), ki, kj);
    }
    // The observer integrates the nominal rule models over one period: a nominal mode faster
    // than the sampling cannot be followed (and would make the design ill-conditioned).
    let fastest = rows
        .iter()
        .take(rules.n_rules())
        .map(|a| fastest_mode(a[0], a[2]))
        .fold(0.0, f64::max);
    let limit = MAX_MODE_PERIOD / config.sample_period;
    if fastest.is_nan() || fastest > limit {
        return Err(format!(
            "Ihat, Jhat, khat, Mhat, ghat, Lhat give a nominal spring mode of about {fastest:.4e} rad/s, faster than controlPeriod = {} s can sample (limit {limit:.4e} rad/s)",
            config.sample_period
        ));
    }
    let b0 = config.eso_stiffness / (n.link_inertia * n.rotor_inertia);
    let eso = Eso::new(&EsoDesign {
        period: config.sample_period,
        bandwidth: config.eso_bandwidth,
        input_gain: b0,
        rows,
        rules: rules.n_rules(),
    })?;
    Ok((eso, b0))
}

/// The two side observers of the encoder estimator (built whatever the choice, so a design
/// error surfaces at initialization).
fn build_side_observers(config: &ControllerConfig) -> Result<(SideObserver, SideObserver), String> {
    let design = SideDesign {
        period: config.sample_period,
        bandwidth: config.observer_bandwidth,
        angle_noise: config.angle_noise,
        velocity_noise: config.use_tachometers.then_some(config.tachometer_noise),
    };
    Ok((SideObserver::new(&design)?, SideObserver::new(&design)?))
}

/// u = Σ m_j(−K_j·z + L_j r) over the first `rules` rules, before saturation.
#[inline]
pub fn pdc_torque(
    m: &[f64; MAX_RULES],
    k: &[[f64; 4]; MAX_RULES],
    l: &[f64; MAX_RULES],
    z: &[f64; 4],
    r: f64,
    rules: usize,
) -> f64 {
    let mut u = 0.0;
    for j in 0..rules.min(MAX_RULES) {
        let kz: f64 = (0..4).map(|i| k[j][i] * z[i]).sum();
        u += m[j] * (l[j] * r - kz);
    }
    u
}

/// Per rule j, the linear rule model in z is q⁗1 = a_j·z + b̂u with γ_j = g_j·M̂ĝL̂/Î and
/// a_j = [−γ_j k̂/Ĵ, 0, −(γ_j + k̂/Î + k̂/Ĵ), 0]; matching a_j − b̂K_j = −c, b̂L_j = 1 gives
/// K_j(0) = (a_j + c)/b̂, L_j(0) = 1/b̂. Unused rules get zero gains.
fn matching_gains(
    config: &ControllerConfig,
    rules: &RuleBase,
    c: &[f64; 4],
) -> ([[f64; 4]; MAX_RULES], [f64; MAX_RULES]) {
    let n = &config.nominal;
    let b = n.input_gain();
    let ki = n.stiffness / n.link_inertia;
    let kj = n.stiffness / n.rotor_inertia;
    let slopes = rules.slopes();
    let mut k0 = [[0.0; 4]; MAX_RULES];
    let mut l0 = [0.0; MAX_RULES];
    for j in 0..rules.n_rules() {
        let a = rule_row(slopes[j] * n.gravity_rate(), ki, kj);
        for i in 0..4 {
            k0[j][i] = (a[i] + c[i]) / b;
        }
        l0[j] = 1.0 / b;
    }
    (k0, l0)
}

/// Last row a of the link-side rule model for gravity rate γ and spring rates k/I, k/J.
pub fn rule_row(gamma: f64, k_over_i: f64, k_over_j: f64) -> [f64; 4] {
    [-gamma * k_over_j, 0.0, -(gamma + k_over_i + k_over_j), 0.0]
}
