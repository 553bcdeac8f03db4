//! CDR as ROS 2 writes it: the 4-byte encapsulation header (`00 01 00 00`, little-endian CDR)
//! followed by the serde-encoded message, via the `cdr-encoding` crate (bounds-checked reads).

use crate::msg::RosMessage;
use byteorder::{BigEndian, LittleEndian};

const CDR_LE: [u8; 4] = [0x00, 0x01, 0x00, 0x00];
const CDR_BE: [u8; 4] = [0x00, 0x00, 0x00, 0x00];

/// Serializes a message to CDR bytes, encapsulation header included.
pub fn encode<M: RosMessage>(msg: &M) -> Result<Vec<u8>, String> {
    let mut out = Vec::with_capacity(64);
    out.extend_from_slice(&CDR_LE);
    cdr_encoding::to_writer::<M, LittleEndian, _>(&mut out, msg).map_err(|e| e.to_string())?;
    Ok(out)
}

/// Deserializes CDR bytes (with their encapsulation header) to a message.
pub fn decode<M: RosMessage>(bytes: &[u8]) -> Result<M, String> {
    let (head, body) = bytes.split_at_checked(4).ok_or_else(|| {
        format!(
            "{} bytes, shorter than the CDR encapsulation header",
            bytes.len()
        )
    })?;
    let r = match [head[0], head[1]] {
        [0x00, 0x01] => cdr_encoding::from_bytes::<M, LittleEndian>(body),
        [0x00, 0x00] => cdr_encoding::from_bytes::<M, BigEndian>(body),
        _ => {
            return Err(format!(
            "unsupported CDR encapsulation {head:02x?} (expected {CDR_LE:02x?} or {CDR_BE:02x?})"
        ))
        }
    };
    r.map(|(m, _)| m).map_err(|e| e.to_string())
}
