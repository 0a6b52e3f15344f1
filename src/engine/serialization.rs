//! The serialized FMU-state format: self-describing and versioned so a state from another model,
//! another interface version (GUID), or a truncated or corrupted buffer is refused, never read.
//!
//! Layout (little endian): magic "TSFZSTAT" | format version u32 | total length u64 |
//! GUID (u32 length + bytes) | state code u32 | initialized u8 | time, start, stop (NaN = none),
//! last successful time f64 | reals (u32 count + f64s) | integers (u32 count + i32s) |
//! booleans (u32 count + u8s) | internal (u32 count + f64s) | FNV-1a-64 checksum of all before.

use super::instance::Snapshot;
use super::model::ModelSpec;
use super::state_machine::State;
use super::values::{check_integer, Values};
use crate::fmi::interface::Interface;
use crate::fmi::vocabulary::BaseType;

const MAGIC: &[u8; 8] = b"TSFZSTAT";
/// The version of the layout above; a buffer of another version is refused.
pub const FORMAT_VERSION: u32 = 1;
const HEADER_LEN: usize = 8 + 4 + 8;
const CHECKSUM_LEN: usize = 8;

/// FNV-1a, 64-bit: the checksum of a serialized state.
pub fn fnv1a_64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf29ce484222325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x100000001b3);
    }
    h
}

/// The bytes of snapshot `s` of the model with `guid` (fmi2SerializeFMUstate).
pub fn serialize(s: &Snapshot, guid: &str) -> Vec<u8> {
    let mut internal = vec![0.0; s.model.internal_len()];
    s.model.save_internal(&mut internal);
    let mut b = Vec::with_capacity(256 + 8 * (s.values.reals.len() + internal.len()));
    b.extend_from_slice(MAGIC);
    b.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    b.extend_from_slice(&0u64.to_le_bytes()); // total length, patched below
    b.extend_from_slice(&(guid.len() as u32).to_le_bytes());
    b.extend_from_slice(guid.as_bytes());
    b.extend_from_slice(&s.state.code().to_le_bytes());
    b.push(s.initialized as u8);
    for t in [
        s.time,
        s.start_time,
        s.stop_time.unwrap_or(f64::NAN),
        s.last_successful_time,
    ] {
        b.extend_from_slice(&t.to_le_bytes());
    }
    b.extend_from_slice(&(s.values.reals.len() as u32).to_le_bytes());
    s.values
        .reals
        .iter()
        .for_each(|v| b.extend_from_slice(&v.to_le_bytes()));
    b.extend_from_slice(&(s.values.integers.len() as u32).to_le_bytes());
    s.values
        .integers
        .iter()
        .for_each(|v| b.extend_from_slice(&v.to_le_bytes()));
    b.extend_from_slice(&(s.values.booleans.len() as u32).to_le_bytes());
    s.values.booleans.iter().for_each(|&v| b.push(v as u8));
    b.extend_from_slice(&(internal.len() as u32).to_le_bytes());
    internal
        .iter()
        .for_each(|v| b.extend_from_slice(&v.to_le_bytes()));
    let total = (b.len() + CHECKSUM_LEN) as u64;
    b[12..20].copy_from_slice(&total.to_le_bytes());
    let sum = fnv1a_64(&b);
    b.extend_from_slice(&sum.to_le_bytes());
    b
}

/// A bounds-checked reader: every read names what was missing.
struct Reader<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], String> {
        let end = self
            .pos
            .checked_add(n)
            .filter(|&e| e <= self.buf.len())
            .ok_or_else(|| format!("serialized state is truncated in {what}"))?;
        let s = &self.buf[self.pos..end];
        self.pos = end;
        Ok(s)
    }
    fn u32(&mut self, what: &str) -> Result<u32, String> {
        let s = self.take(4, what)?;
        Ok(u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
    }
    fn f64(&mut self, what: &str) -> Result<f64, String> {
        let s = self.take(8, what)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(s);
        Ok(f64::from_le_bytes(a))
    }
    fn count(&mut self, what: &str, expected: usize) -> Result<usize, String> {
        let n = self.u32(what)? as usize;
        if n != expected {
            return Err(format!(
                "serialized state has {n} {what}, this model has {expected}"
            ));
        }
        Ok(n)
    }
}

/// The snapshot in `buf`, checked against the model `spec` and its `guid` (fmi2DeSerializeFMUstate):
/// every refusal (truncated, foreign, corrupted, values out of range) says why.
pub fn deserialize(buf: &[u8], spec: &'static ModelSpec, guid: &str) -> Result<Snapshot, String> {
    if buf.len() < HEADER_LEN + CHECKSUM_LEN {
        return Err(format!(
            "serialized state is truncated: {} bytes",
            buf.len()
        ));
    }
    if &buf[..8] != MAGIC {
        return Err("not a serialized state of this library (bad magic tag)".into());
    }
    let version = u32::from_le_bytes([buf[8], buf[9], buf[10], buf[11]]);
    if version != FORMAT_VERSION {
        return Err(format!(
            "serialized state has format version {version}, this library reads {FORMAT_VERSION}"
        ));
    }
    let mut total = [0u8; 8];
    total.copy_from_slice(&buf[12..20]);
    let total = u64::from_le_bytes(total);
    if total != buf.len() as u64 {
        return Err(format!(
            "serialized state is {} bytes but declares {total} (truncated or padded)",
            buf.len()
        ));
    }
    let (body, sum) = buf.split_at(buf.len() - CHECKSUM_LEN);
    let mut expected = [0u8; 8];
    expected.copy_from_slice(sum);
    if fnv1a_64(body) != u64::from_le_bytes(expected) {
        return Err("serialized state is corrupted (checksum mismatch)".into());
    }
    let mut r = Reader {
        buf: body,
        pos: HEADER_LEN,
    };
    let glen = r.u32("GUID length")? as usize;
    let stored_guid = r.take(glen, "GUID")?;
    if stored_guid != guid.as_bytes() {
        return Err(format!(
            "serialized state belongs to GUID {}, this instance is {} {guid}",
            String::from_utf8_lossy(stored_guid),
            spec.model_identifier
        ));
    }
    let code = r.u32("state")?;
    let state = State::from_code(code)
        .ok_or_else(|| format!("serialized state has an unknown machine state {code}"))?;
    let initialized = r.take(1, "flags")?[0] != 0;
    let time = r.f64("time")?;
    let start_time = r.f64("start time")?;
    let stop = r.f64("stop time")?;
    let last_successful_time = r.f64("last successful time")?;
    let iface = (spec.interface)();
    let mut values = Values::from_start(iface);
    r.count("reals", iface.count(BaseType::Real))?;
    for v in values.reals.iter_mut() {
        *v = r.f64("reals")?;
    }
    r.count("integers", iface.count(BaseType::Integer))?;
    for v in values.integers.iter_mut() {
        let s = r.take(4, "integers")?;
        *v = i32::from_le_bytes([s[0], s[1], s[2], s[3]]);
    }
    r.count("booleans", iface.count(BaseType::Boolean))?;
    for v in values.booleans.iter_mut() {
        *v = r.take(1, "booleans")?[0] != 0;
    }
    let mut model = (spec.create)();
    r.count("internal words", model.internal_len())?;
    let mut internal = vec![0.0; model.internal_len()];
    for v in internal.iter_mut() {
        *v = r.f64("internal state")?;
    }
    if r.pos != body.len() {
        return Err("serialized state has trailing bytes".into());
    }
    let stop_time = (!stop.is_nan()).then_some(stop);
    check_times(time, start_time, stop_time, last_successful_time)?;
    check_flags(state, initialized)?;
    check_values(iface, &values, &internal)?;
    model.restore_internal(&mut values, initialized, start_time, &internal)?;
    model.check_restored_time(time)?;
    Ok(Snapshot {
        model_identifier: spec.model_identifier,
        state,
        initialized,
        time,
        start_time,
        stop_time,
        last_successful_time,
        values,
        model,
    })
}

/// The times a restored instance will trust: finite, and start <= last successful <= time
/// (every state this library writes satisfies this), stop (if any) finite and >= start.
fn check_times(time: f64, start: f64, stop: Option<f64>, last: f64) -> Result<(), String> {
    let all = [time, start, last, stop.unwrap_or(start)];
    if !all.iter().all(|t| t.is_finite()) {
        return Err(format!("serialized state has a non-finite time (time {time}, start {start}, stop {stop:?}, last successful {last})"));
    }
    // The master's communication point matches the FMU's time within a relative 1e-8.
    let tol = |t: f64| 1e-8 * t.abs().max(1.0);
    if !(start <= last + tol(last) && last <= time + tol(time) && stop.is_none_or(|s| s >= start)) {
        return Err(format!("serialized state has inconsistent times (time {time}, start {start}, stop {stop:?}, last successful {last})"));
    }
    Ok(())
}

/// The machine state and the initialized flag must be a pair this library can produce.
fn check_flags(state: State, initialized: bool) -> Result<(), String> {
    let ok = match state {
        State::Instantiated | State::InitializationMode => !initialized,
        State::StepComplete | State::StepFailed | State::StepCanceled | State::Terminated => {
            initialized
        }
        _ => true,
    };
    if ok {
        Ok(())
    } else {
        Err(format!(
            "serialized state is in state {} with initialized = {initialized}",
            state.name()
        ))
    }
}

/// Every Real a master can set finite (fmi2SetReal accepts nothing else), every enumeration an
/// item of its type, every internal word finite. A computed Real (output or local) may be
/// non-finite: a state whose inputs make the arm's acceleration overflow carries der(x) = ±inf,
/// and an instance must be able to restore every state it serializes.
fn check_values(iface: &Interface, values: &Values, internal: &[f64]) -> Result<(), String> {
    for var in iface
        .variables
        .iter()
        .filter(|v| v.var_type.base() == BaseType::Real && v.settable_before_step())
    {
        let vr = var.value_reference;
        if values
            .reals
            .get(vr as usize)
            .is_some_and(|x| !x.is_finite())
        {
            return Err(format!(
                "serialized state has a non-finite Real (value reference {vr}, {})",
                var.name
            ));
        }
    }
    for var in iface
        .variables
        .iter()
        .filter(|v| v.var_type.base() == BaseType::Integer)
    {
        check_integer(var, values.integers[var.value_reference as usize])
            .map_err(|e| format!("serialized state: {e}"))?;
    }
    if internal.iter().any(|x| !x.is_finite()) {
        return Err("serialized state has a non-finite internal word".into());
    }
    Ok(())
}
