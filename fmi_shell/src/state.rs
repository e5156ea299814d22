//! FMU states: the snapshot `fmi2GetFMUstate` takes, and its serialised form.
//!
//! Byte layout of a serialised state (all integers little-endian):
//!
//! | bytes | content |
//! |---|---|
//! | 8 | magic `HEVFMUST` |
//! | 4 | shell format version ([`FORMAT_VERSION`]) |
//! | 4 | model state version ([`crate::Model::STATE_VERSION`]) |
//! | 2 + n | length and UTF-8 bytes of the FMU's GUID |
//! | 8 + m | length and bytes of the payload (bincode of [`Snapshot`]) |
//! | 4 | CRC-32 (IEEE) of everything before it |
//!
//! A blob that is truncated, altered, of another format or model version, or of another FMU
//! (GUID) is rejected with a message saying which check failed.

use serde::{Deserialize, Serialize};

use crate::variables::Values;

/// Magic bytes at the start of every serialised state.
pub const MAGIC: &[u8; 8] = b"HEVFMUST";
/// Version of the serialised layout written by this shell.
pub const FORMAT_VERSION: u32 = 1;

/// The FMI phase an instance is in (FMI 2.0 §4.2.4 state machine, co-simulation). The
/// shell steps synchronously, so `stepInProgress` and `stepCanceled` never occur.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Phase {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
    Fatal,
}

impl Phase {
    /// Bit of this phase in a function's mask of allowed phases.
    pub const fn bit(self) -> u32 {
        1 << self as u32
    }
    /// The name the FMI standard uses for the state.
    pub const fn fmi_name(self) -> &'static str {
        match self {
            Phase::Instantiated => "instantiated",
            Phase::InitializationMode => "initializationMode",
            Phase::StepComplete => "stepComplete",
            Phase::StepFailed => "stepFailed",
            Phase::Terminated => "terminated",
            Phase::Error => "error",
            Phase::Fatal => "fatal",
        }
    }
}

/// Everything needed to continue an instance bit-identically from the moment it was taken.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Snapshot<S> {
    pub phase: Phase,
    pub time: f64,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    pub values: Values,
    /// The model's state; `None` before initialisation.
    pub model_state: Option<S>,
}

/// Why a serialised state was refused.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum StateError {
    TooShort(usize),
    BadMagic,
    FormatVersion(u32),
    ModelVersion { found: u32, expected: u32 },
    ForeignGuid(String),
    Length,
    Checksum,
    Decode(String),
    Encode(String),
}

impl std::fmt::Display for StateError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StateError::TooShort(n) => write!(f, "serialized FMU state of {n} bytes is too short"),
            StateError::BadMagic => write!(f, "serialized FMU state does not start with the HEVFMUST magic"),
            StateError::FormatVersion(v) => {
                write!(f, "serialized FMU state has format version {v}, this FMU reads {FORMAT_VERSION}")
            }
            StateError::ModelVersion { found, expected } => {
                write!(f, "serialized FMU state has model state version {found}, this FMU reads {expected}")
            }
            StateError::ForeignGuid(g) => write!(f, "serialized FMU state belongs to another FMU (GUID {g})"),
            StateError::Length => write!(f, "serialized FMU state is truncated or has trailing bytes"),
            StateError::Checksum => write!(f, "serialized FMU state fails its CRC-32 check (corrupted)"),
            StateError::Decode(e) => write!(f, "serialized FMU state cannot be decoded: {e}"),
            StateError::Encode(e) => write!(f, "FMU state cannot be serialized: {e}"),
        }
    }
}

/// Writes a snapshot in the layout above.
pub fn encode<S: Serialize>(snapshot: &Snapshot<S>, guid: &str, model_version: u32) -> Result<Vec<u8>, StateError> {
    let payload = bincode::serialize(snapshot).map_err(|e| StateError::Encode(e.to_string()))?;
    let guid_len = u16::try_from(guid.len()).map_err(|_| StateError::Encode("GUID too long".to_owned()))?;
    let mut out = Vec::with_capacity(payload.len() + guid.len() + 30);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&model_version.to_le_bytes());
    out.extend_from_slice(&guid_len.to_le_bytes());
    out.extend_from_slice(guid.as_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&payload);
    let crc = crc32fast::hash(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    Ok(out)
}

/// Reads `n` bytes at `*at`, advancing it.
fn take<'a>(bytes: &'a [u8], at: &mut usize, n: usize) -> Result<&'a [u8], StateError> {
    let end = at.checked_add(n).ok_or(StateError::Length)?;
    let slice = bytes.get(*at..end).ok_or(StateError::Length)?;
    *at = end;
    Ok(slice)
}

fn le_u32(b: &[u8]) -> u32 {
    let mut a = [0u8; 4];
    a.copy_from_slice(b);
    u32::from_le_bytes(a)
}

/// Checks and reads a serialised snapshot of the FMU with `guid`.
pub fn decode<S: for<'de> Deserialize<'de>>(
    bytes: &[u8],
    guid: &str,
    model_version: u32,
) -> Result<Snapshot<S>, StateError> {
    if bytes.len() < MAGIC.len() + 4 + 4 + 2 + 8 + 4 {
        return Err(StateError::TooShort(bytes.len()));
    }
    if &bytes[..8] != MAGIC {
        return Err(StateError::BadMagic);
    }
    let (body, crc) = bytes.split_at(bytes.len() - 4);
    let mut at = 8;
    let format = le_u32(take(body, &mut at, 4)?);
    if format != FORMAT_VERSION {
        return Err(StateError::FormatVersion(format));
    }
    if crc32fast::hash(body) != le_u32(crc) {
        return Err(StateError::Checksum);
    }
    // The FMU's identity first (a state of another FMU is that, whatever its version).
    let found = le_u32(take(body, &mut at, 4)?);
    let guid_len = take(body, &mut at, 2)?;
    let guid_len = u16::from_le_bytes([guid_len[0], guid_len[1]]) as usize;
    let their_guid = String::from_utf8_lossy(take(body, &mut at, guid_len)?).into_owned();
    if their_guid != guid {
        return Err(StateError::ForeignGuid(their_guid));
    }
    if found != model_version {
        return Err(StateError::ModelVersion { found, expected: model_version });
    }
    let mut len = [0u8; 8];
    len.copy_from_slice(take(body, &mut at, 8)?);
    let len = usize::try_from(u64::from_le_bytes(len)).map_err(|_| StateError::Length)?;
    let payload = take(body, &mut at, len)?;
    if at != body.len() {
        return Err(StateError::Length);
    }
    bincode::deserialize(payload).map_err(|e| StateError::Decode(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn snapshot() -> Snapshot<(f64, u32)> {
        Snapshot {
            phase: Phase::StepComplete,
            time: 1.5,
            start_time: 0.0,
            stop_time: Some(10.0),
            values: Values {
                real: vec![1.0, f64::MIN_POSITIVE],
                integer: vec![3],
                boolean: vec![true],
                string: vec!["a ü".to_owned()],
            },
            model_state: Some((0.1 + 0.2, 7)),
        }
    }

    #[test]
    fn round_trip_is_bit_identical() {
        let blob = encode(&snapshot(), "{g}", 1).unwrap();
        let back: Snapshot<(f64, u32)> = decode(&blob, "{g}", 1).unwrap();
        assert_eq!(back.values, snapshot().values);
        assert_eq!(back.model_state.unwrap().0.to_bits(), (0.1f64 + 0.2).to_bits());
        assert_eq!(encode(&back, "{g}", 1).unwrap(), blob);
    }

    #[test]
    fn every_kind_of_damage_is_rejected() {
        let blob = encode(&snapshot(), "{g}", 1).unwrap();
        let check = |b: &[u8]| decode::<(f64, u32)>(b, "{g}", 1).err();
        assert_eq!(check(&blob[..10]), Some(StateError::TooShort(10)));
        assert_eq!(check(&blob[..blob.len() - 1]), Some(StateError::Checksum));
        let mut flipped = blob.clone();
        flipped[40] ^= 0x01;
        assert_eq!(check(&flipped), Some(StateError::Checksum));
        let mut magic = blob.clone();
        magic[0] = b'X';
        assert_eq!(check(&magic), Some(StateError::BadMagic));
        let mut version = blob.clone();
        version[8] = 9;
        assert_eq!(check(&version), Some(StateError::FormatVersion(9)));
        assert_eq!(decode::<(f64, u32)>(&blob, "{other}", 1).err(), Some(StateError::ForeignGuid("{g}".to_owned())));
        assert_eq!(
            decode::<(f64, u32)>(&blob, "{g}", 2).err(),
            Some(StateError::ModelVersion { found: 1, expected: 2 })
        );
        let mut trailing = blob[..blob.len() - 4].to_vec();
        trailing.push(0);
        let crc = crc32fast::hash(&trailing);
        trailing.extend_from_slice(&crc.to_le_bytes());
        assert_eq!(check(&trailing), Some(StateError::Length));
    }
}
