//! CDR, as the messages travel: [`encode`] writes the 4-byte encapsulation header of
//! little-endian plain CDR (`00 01 00 00`, what `ros2-client` and every ROS 2 RMW send)
//! and the body, [`decode`] reads it back and refuses other encapsulations, a truncated
//! body and trailing bytes (a message of another size than its type).

use byteorder::{BigEndian, LittleEndian};
use rustdds::serialization::{from_bytes, to_vec};
use serde::{Serialize, de::DeserializeOwned};

/// The encapsulation header of little-endian plain CDR.
pub const CDR_LE: [u8; 4] = [0x00, 0x01, 0x00, 0x00];
/// The encapsulation header of big-endian plain CDR.
pub const CDR_BE: [u8; 4] = [0x00, 0x00, 0x00, 0x00];

/// A payload that does not decode.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum CdrError {
    /// Not plain CDR.
    #[error("encapsulation {0:02x?}: allowed plain CDR (00 00 or 00 01)")]
    Encapsulation(Vec<u8>),
    /// The body does not decode as the type.
    #[error("CDR body: {0}")]
    Body(String),
    /// Bytes left over after the type's fields (CDR pads to 4 at most).
    #[error("{extra} bytes after the message's {used}: not a message of this type")]
    Trailing {
        /// Bytes decoded.
        used: usize,
        /// Bytes left.
        extra: usize,
    },
}

/// `msg` as a little-endian CDR payload with its encapsulation header.
pub fn encode<T: Serialize>(msg: &T) -> Vec<u8> {
    let mut out = CDR_LE.to_vec();
    // Serializing plain data to a Vec cannot fail.
    out.extend(to_vec::<T, LittleEndian>(msg).unwrap_or_default());
    out
}

/// The message of a CDR payload (either byte order).
pub fn decode<T: DeserializeOwned>(payload: &[u8]) -> Result<T, CdrError> {
    if payload.len() < 4 || payload[0] != 0 || payload[1] > 1 {
        return Err(CdrError::Encapsulation(
            payload[..payload.len().min(4)].to_vec(),
        ));
    }
    let body = &payload[4..];
    let (msg, used) = if payload[..2] == CDR_LE[..2] {
        from_bytes::<T, LittleEndian>(body)
    } else {
        from_bytes::<T, BigEndian>(body)
    }
    .map_err(|e| CdrError::Body(e.to_string()))?;
    let extra = body.len() - used.min(body.len());
    if extra >= 4 {
        return Err(CdrError::Trailing { used, extra });
    }
    Ok(msg)
}

/// `msg` through the wire format and back (what a subscriber receives).
pub fn round_trip<T: Serialize + DeserializeOwned>(msg: &T) -> Result<T, CdrError> {
    decode(&encode(msg))
}
