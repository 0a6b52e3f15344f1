//! Reading the sensor model's parameters and writing the measured outputs: shared by the plant
//! FMU and the closed-loop FMU so both measure identically.

use super::declarations::{SensorOutputVars, SensorVars, VELOCITY_SENSOR};
use crate::engine::values::Values;
use crate::plant::sensor::{SensorConfig, Sensors, VelocitySensor};

/// The sensor chain configured by the model's sensor parameters (refused: the first bad one).
pub fn read_sensors(v: &Values, s: &SensorVars) -> Result<Sensors, String> {
    let item = v.integer(s.velocity);
    let velocity = VelocitySensor::from_item(item)
        .ok_or_else(|| VELOCITY_SENSOR.refusal("velocitySensor", item))?;
    let config = SensorConfig::from_parameters(
        v.integer(s.link_counts),
        v.integer(s.motor_counts),
        velocity,
        v.real(s.noise),
        v.integer(s.seed),
    )?;
    Ok(Sensors::new(config))
}

/// The measured state into the outputs `y[1..4]`.
pub fn write_measured(v: &mut Values, o: &SensorOutputVars, y: &[f64; 4]) {
    for (r, y) in o.y.iter().zip(y) {
        v.set_real(*r, *y);
    }
}
