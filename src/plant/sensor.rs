//! What a real arm's sensors report: angles rounded to an encoder's resolution, velocities from a
//! tachometer with white Gaussian noise or from differencing the encoder counts. The noise comes
//! from a seeded generator whose whole state is a few words, so a saved FMU state replays the
//! same noise (bit for bit) and nothing allocates per sample.

use std::f64::consts::PI;

use super::defaults as d;

/// How the measured velocities are obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VelocitySensor {
    /// True velocity plus white Gaussian noise of standard deviation `velocity_noise`.
    Tachometer,
    /// Backward difference of the measured (quantised) angles over the sample period.
    EncoderDifference,
}

/// Sensor parameters; the default is exact sensors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorConfig {
    /// Link encoder counts per revolution (0 = exact angle).
    pub link_counts: u32,
    /// Motor encoder counts per revolution (0 = exact angle).
    pub motor_counts: u32,
    /// How the velocities are measured.
    pub velocity: VelocitySensor,
    /// Standard deviation of the tachometer noise (rad/s), per sample.
    pub velocity_noise: f64,
    /// Seed of the noise generator.
    pub seed: u64,
}

impl VelocitySensor {
    /// The sensor of the FMU's `velocitySensor` enumeration item.
    pub fn from_item(item: i32) -> Option<VelocitySensor> {
        match item {
            1 => Some(VelocitySensor::Tachometer),
            2 => Some(VelocitySensor::EncoderDifference),
            _ => None,
        }
    }
}

impl Default for SensorConfig {
    /// Exact sensors, from the declarations.
    fn default() -> Self {
        Self {
            link_counts: d::LINK_COUNTS.default as u32,
            motor_counts: d::MOTOR_COUNTS.default as u32,
            velocity: VelocitySensor::from_item(d::VELOCITY_SENSOR.default)
                .unwrap_or(VelocitySensor::Tachometer),
            velocity_noise: d::VELOCITY_NOISE.default,
            seed: d::NOISE_SEED.default as u64,
        }
    }
}

impl SensorConfig {
    /// The configuration from the FMU's integer codes and noise level, each checked against its
    /// range in [`super::defaults`] (the caller maps the `velocitySensor` item with
    /// [`VelocitySensor::from_item`] and words its refusal with the enumeration's item names).
    pub fn from_parameters(
        link_counts: i32,
        motor_counts: i32,
        velocity: VelocitySensor,
        velocity_noise: f64,
        seed: i32,
    ) -> Result<Self, String> {
        d::LINK_COUNTS.check(link_counts)?;
        d::MOTOR_COUNTS.check(motor_counts)?;
        d::NOISE_SEED.check(seed)?;
        d::VELOCITY_NOISE.check(velocity_noise)?;
        Ok(Self {
            link_counts: link_counts as u32,
            motor_counts: motor_counts as u32,
            velocity,
            velocity_noise,
            seed: seed as u64,
        })
    }
}

/// splitmix64: a 64-bit state, full period, passes BigCrush; enough for sensor noise and
/// trivially serialisable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NoiseGenerator {
    state: u64,
}

impl NoiseGenerator {
    /// The generator started at `seed`.
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    #[inline]
    fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Two independent standard normals (Box–Muller): one sample of both velocity channels.
    #[inline]
    pub fn normal_pair(&mut self) -> (f64, f64) {
        const SCALE: f64 = 1.0 / (1u64 << 53) as f64;
        let u1 = ((self.next_u64() >> 11) + 1) as f64 * SCALE; // (0, 1]
        let u2 = (self.next_u64() >> 11) as f64 * SCALE; // [0, 1)
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (2.0 * PI * u2).sin_cos();
        (r * c, r * s)
    }

    /// The whole state (an FMU state saves it).
    pub fn state(&self) -> u64 {
        self.state
    }
}

/// The sensor chain with its memory (generator state, previous measured angles).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sensors {
    /// What the sensors are.
    pub config: SensorConfig,
    rng: NoiseGenerator,
    prev_angles: [f64; 2],
}

/// Words of sensor memory in an FMU state: generator state as two 32-bit halves, two angles.
pub const STATE_LEN: usize = 4;

fn quantise(x: f64, counts: u32) -> f64 {
    if counts == 0 {
        x
    } else {
        let step = 2.0 * PI / counts as f64;
        (x / step).round() * step
    }
}

impl Sensors {
    /// The chain of `config`, its generator at the configured seed.
    pub fn new(config: SensorConfig) -> Self {
        Self {
            config,
            rng: NoiseGenerator::new(config.seed),
            prev_angles: [0.0; 2],
        }
    }

    fn angles(&self, x: &[f64; 4]) -> [f64; 2] {
        [
            quantise(x[0], self.config.link_counts),
            quantise(x[2], self.config.motor_counts),
        ]
    }

    /// First measurement of a run: the generator restarts from the seed; a differencing
    /// velocity sensor has no history yet and reports the true velocity (a sensor that has been
    /// running while the arm was at rest or moving steadily).
    pub fn start(&mut self, x: &[f64; 4]) -> [f64; 4] {
        self.rng = NoiseGenerator::new(self.config.seed);
        let q = self.angles(x);
        self.prev_angles = q;
        match self.config.velocity {
            VelocitySensor::Tachometer => self.tachometer(q, x),
            VelocitySensor::EncoderDifference => [q[0], x[1], q[1], x[3]],
        }
    }

    /// Measurement after a sample period h > 0 since the previous one.
    #[inline]
    pub fn measure(&mut self, x: &[f64; 4], h: f64) -> [f64; 4] {
        let q = self.angles(x);
        let y = match self.config.velocity {
            VelocitySensor::Tachometer => self.tachometer(q, x),
            VelocitySensor::EncoderDifference => [
                q[0],
                (q[0] - self.prev_angles[0]) / h,
                q[1],
                (q[1] - self.prev_angles[1]) / h,
            ],
        };
        self.prev_angles = q;
        y
    }

    #[inline]
    fn tachometer(&mut self, q: [f64; 2], x: &[f64; 4]) -> [f64; 4] {
        let s = self.config.velocity_noise;
        if s == 0.0 {
            return [q[0], x[1], q[1], x[3]];
        }
        let (n1, n2) = self.rng.normal_pair();
        [q[0], x[1] + s * n1, q[1], x[3] + s * n2]
    }

    /// Memory as exact small integers and angles, so an FMU state can carry it in f64 words.
    pub fn save(&self, out: &mut [f64; STATE_LEN]) {
        let s = self.rng.state();
        out[0] = (s >> 32) as f64;
        out[1] = (s & 0xFFFF_FFFF) as f64;
        out[2] = self.prev_angles[0];
        out[3] = self.prev_angles[1];
    }

    /// Inverse of `save`; refuses words that `save` cannot have written.
    pub fn restore(&mut self, buf: &[f64; STATE_LEN]) -> Result<(), String> {
        let word = |v: f64| {
            if v.fract() == 0.0 && (0.0..4_294_967_296.0).contains(&v) {
                Ok(v as u64)
            } else {
                Err(format!(
                    "sensor state: noise-generator word {v} is not a 32-bit integer"
                ))
            }
        };
        let state = (word(buf[0])? << 32) | word(buf[1])?;
        if !(buf[2].is_finite() && buf[3].is_finite()) {
            return Err("sensor state: previous angles are not finite".into());
        }
        self.rng = NoiseGenerator { state };
        self.prev_angles = [buf[2], buf[3]];
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameters_are_checked_against_their_declarations() {
        let tacho = VelocitySensor::Tachometer;
        let diff = VelocitySensor::EncoderDifference;
        assert!(SensorConfig::from_parameters(65536, 0, diff, 0.01, 3).is_ok());
        let err = SensorConfig::from_parameters(-1, 0, tacho, 0.0, 1).unwrap_err();
        assert!(err.starts_with("linkEncoderCounts"), "{err}");
        let err = SensorConfig::from_parameters(0, 0, tacho, 0.0, -2).unwrap_err();
        assert!(err.starts_with("noiseSeed"), "{err}");
        assert_eq!(VelocitySensor::from_item(3), None);
        let err = SensorConfig::from_parameters(0, 0, tacho, f64::NAN, 1).unwrap_err();
        assert!(err.starts_with("velocityNoise"), "{err}");
        assert_eq!(
            SensorConfig::default().link_counts,
            0,
            "default: exact sensors"
        );
    }

    #[test]
    fn quantisation_rounds_to_the_nearest_count() {
        let step = 2.0 * PI / 65536.0;
        assert_eq!(quantise(0.4 * step, 65536), 0.0);
        assert_eq!(quantise(0.6 * step, 65536), step);
        assert_eq!(quantise(-1.6 * step, 65536), -2.0 * step);
        assert_eq!(quantise(0.123, 0), 0.123);
    }

    #[test]
    fn noise_has_the_requested_moments() {
        let mut g = NoiseGenerator::new(7);
        let n = 200_000;
        let (mut sum, mut sq, mut cross) = (0.0, 0.0, 0.0);
        for _ in 0..n {
            let (a, b) = g.normal_pair();
            sum += a + b;
            sq += a * a + b * b;
            cross += a * b;
        }
        let m = 2.0 * n as f64;
        assert!((sum / m).abs() < 0.01);
        assert!((sq / m - 1.0).abs() < 0.01);
        assert!((cross / n as f64).abs() < 0.01);
    }

    #[test]
    fn differencing_reports_count_steps_over_h() {
        let cfg = SensorConfig {
            link_counts: 65536,
            motor_counts: 65536,
            velocity: VelocitySensor::EncoderDifference,
            ..SensorConfig::default()
        };
        let mut s = Sensors::new(cfg);
        s.start(&[0.0; 4]);
        let step = 2.0 * PI / 65536.0;
        let y = s.measure(&[3.2 * step, 0.0, -1.2 * step, 0.0], 1e-3);
        assert!((y[1] - 3.0 * step / 1e-3).abs() < 1e-9);
        assert!((y[3] + step / 1e-3).abs() < 1e-9);
    }

    #[test]
    fn save_and_restore_replay_the_same_noise() {
        let cfg = SensorConfig {
            velocity_noise: 0.01,
            seed: 42,
            ..SensorConfig::default()
        };
        let mut a = Sensors::new(cfg);
        a.start(&[0.0; 4]);
        a.measure(&[0.1; 4], 1e-3);
        let mut words = [0.0; STATE_LEN];
        a.save(&mut words);
        let mut b = Sensors::new(cfg);
        b.restore(&words).unwrap();
        for _ in 0..10 {
            assert_eq!(a.measure(&[0.2; 4], 1e-3), b.measure(&[0.2; 4], 1e-3));
        }
        assert!(b.restore(&[0.5, 0.0, 0.0, 0.0]).is_err());
    }
}
