//! The byte encoding of run.bin's records: bincode 2 through serde, standard
//! configuration (little-endian, variable-length integers; an `f64` is its 8 IEEE-754
//! bytes, so every float reads back bit for bit). This is the only module that names
//! bincode: a change of encoding is a change of [`crate::runbin::FORMAT_VERSION`].

use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::error::RecordError;

/// Largest number of bytes one decoded record may claim (strings, vectors): garbage
/// that passes the magic bytes can never make the reader allocate more than this.
const LIMIT: usize = 256 << 20;

fn config() -> impl bincode::config::Config {
    bincode::config::standard().with_limit::<LIMIT>()
}

/// Encode `value` and append its bytes to `out`.
pub fn encode_into<T: Serialize>(value: &T, out: &mut Vec<u8>) -> Result<(), RecordError> {
    let bytes = bincode::serde::encode_to_vec(value, config())
        .map_err(|e| RecordError::Encode { what: "a run.bin record".into(), why: e.to_string() })?;
    out.extend_from_slice(&bytes);
    Ok(())
}

/// Decode one value that must fill `bytes` exactly.
pub fn decode<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, String> {
    let (v, used): (T, usize) = bincode::serde::decode_from_slice(bytes, config()).map_err(|e| e.to_string())?;
    if used != bytes.len() {
        return Err(format!("{} unexpected bytes after the record", bytes.len() - used));
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_round_trip_bit_for_bit() {
        let v: Vec<f64> = vec![0.1, -0.0, f64::NAN, f64::INFINITY, f64::MIN_POSITIVE, 1e-300];
        let mut b = Vec::new();
        encode_into(&v, &mut b).unwrap();
        let w: Vec<f64> = decode(&b).unwrap();
        assert_eq!(
            v.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            w.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        );
    }

    #[test]
    fn garbage_is_an_error_not_a_panic_or_a_huge_allocation() {
        // a string claiming 2^60 bytes
        let b = [0xFFu8, 0, 0, 0, 0, 0, 0, 0x10, 1, 2, 3];
        assert!(decode::<String>(&b).is_err());
        assert!(decode::<Vec<f64>>(&b).is_err());
        assert!(decode::<u64>(&[]).is_err());
        let mut b = Vec::new();
        encode_into(&7u32, &mut b).unwrap();
        b.push(0);
        assert!(decode::<u32>(&b).unwrap_err().contains("unexpected bytes"));
    }
}
