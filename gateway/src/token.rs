//! The run's shared secret between its two gateways, and the count of what a foreign
//! Zenoh peer sent (docs/hosts.md "Security").
//!
//! The home gateway draws a token of [`TOKEN_BYTES`] random bytes at start and gives it
//! only to the one joining gateway whose handshake it accepted. Each gateway attaches
//! it to every sample it puts on the run's keys (`cordon/RUN/down`, `cordon/RUN/up`)
//! and drops, and counts, every sample that arrives without it: any other Zenoh peer
//! that reached the endpoint and publishes there.

use std::io::Read;
use std::sync::atomic::{AtomicU64, Ordering};

use zenoh::sample::Sample;

/// The token's length (bytes): 128 random bits.
pub const TOKEN_BYTES: usize = 16;

/// The shared secret of one run's two gateways.
#[derive(Clone, PartialEq, Eq)]
pub struct Token([u8; TOKEN_BYTES]);

impl std::fmt::Debug for Token {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Token(..)")
    }
}

impl Token {
    /// A new token from the kernel's random source.
    pub fn draw() -> Result<Self, String> {
        let mut b = [0u8; TOKEN_BYTES];
        std::fs::File::open("/dev/urandom")
            .and_then(|mut f| f.read_exact(&mut b))
            .map_err(|e| format!("gateway: cannot read /dev/urandom for the run's token: {e}"))?;
        Ok(Token(b))
    }

    /// Lowercase hex (the handshake's `token=` field).
    pub fn hex(&self) -> String {
        self.0.iter().map(|b| format!("{b:02x}")).collect()
    }

    /// Inverse of [`Token::hex`].
    pub fn parse(s: &str) -> Result<Self, String> {
        let bad = || format!("token {s:?}: expected {} hex digits", 2 * TOKEN_BYTES);
        if s.len() != 2 * TOKEN_BYTES || !s.is_ascii() {
            return Err(bad());
        }
        let mut b = [0u8; TOKEN_BYTES];
        for (i, byte) in b.iter_mut().enumerate() {
            *byte = u8::from_str_radix(&s[2 * i..2 * i + 2], 16).map_err(|_| bad())?;
        }
        Ok(Token(b))
    }

    /// The bytes attached to every sample.
    pub fn bytes(&self) -> &[u8] {
        &self.0
    }

    /// True when `sample` carries this token (compared in constant time).
    pub fn admits(&self, sample: &Sample) -> bool {
        let Some(a) = sample.attachment() else { return false };
        let a = a.to_bytes();
        a.len() == TOKEN_BYTES && a.iter().zip(&self.0).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
    }
}

/// Samples dropped because they came without the run's token (shared by a gateway's
/// threads).
#[derive(Debug, Default)]
pub struct Foreign {
    count: AtomicU64,
}

impl Foreign {
    /// Counts one dropped sample of `key`; the first is told on stderr at once.
    pub fn note(&self, key: &str) {
        if self.count.fetch_add(1, Ordering::Relaxed) == 0 {
            eprintln!(
                "gateway: dropped a sample on {key} from a Zenoh peer other than the run's other gateway \
                 (without the run's token); counting them"
            );
        }
    }

    /// Dropped so far.
    pub fn count(&self) -> u64 {
        self.count.load(Ordering::Relaxed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hex_round_trip() {
        let t = Token::draw().unwrap();
        assert_eq!(Token::parse(&t.hex()).unwrap(), t);
        assert_ne!(Token::draw().unwrap(), t);
        assert!(Token::parse("00").is_err());
        assert!(Token::parse(&"zz".repeat(TOKEN_BYTES)).is_err());
    }
}
