//! A small, version-stable PRNG (SplitMix64 seeding xoshiro256**).
//!
//! Written here rather than taken from a crate so the bit stream can never change
//! under a dependency update: same scenario + seed -> same bits, forever.

/// xoshiro256** seeded through SplitMix64.
#[derive(Debug, Clone)]
pub struct Rng {
    s: [u64; 4],
}

fn splitmix(x: &mut u64) -> u64 {
    *x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *x;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Independent streams drawn from one run seed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stream {
    UgvInit = 1,
    UavInit = 2,
    Target = 3,
    /// Per-agent communication noise; the agent id is added.
    Comm = 1000,
    /// Dropped neighbour updates ([`hashed_uniform`]).
    Drop = 1001,
}

/// A uniform number in [0, 1) that is a pure function of its arguments (no state):
/// draws that must not depend on the order in which they are made, e.g. whether agent
/// `a`'s update of vehicle `b` on tick `t` is dropped.
pub fn hashed_uniform(seed: u64, stream: Stream, a: u64, b: u64, t: u64) -> f64 {
    let mut x = seed ^ (stream as u64).wrapping_mul(0xD1B5_4A32_D192_ED03);
    x ^= splitmix(&mut a.clone()).rotate_left(17);
    x ^= splitmix(&mut b.wrapping_add(0x632B_E59B_D9B4_E019)).rotate_left(31);
    x ^= splitmix(&mut t.wrapping_add(0x9E6C_63D0_676A_9A99)).rotate_left(47);
    (splitmix(&mut x) >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

impl Rng {
    /// A generator for `stream` of run `seed` (plus `sub`, e.g. an agent id).
    pub fn new(seed: u64, stream: Stream, sub: u64) -> Self {
        let mut x =
            seed ^ (stream as u64).wrapping_mul(0xD1B5_4A32_D192_ED03) ^ sub.wrapping_mul(0x8CB9_2BA7_2F3D_8DD7);
        let s = [splitmix(&mut x), splitmix(&mut x), splitmix(&mut x), splitmix(&mut x)];
        Rng { s }
    }

    pub fn next_u64(&mut self) -> u64 {
        let r = self.s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = self.s[1] << 17;
        self.s[2] ^= self.s[0];
        self.s[3] ^= self.s[1];
        self.s[1] ^= self.s[2];
        self.s[0] ^= self.s[3];
        self.s[2] ^= t;
        self.s[3] = self.s[3].rotate_left(45);
        r
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// Standard normal (Box–Muller; one draw per call, the pair's twin discarded).
    pub fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform(); // (0, 1]
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_stream_and_streams_differ() {
        let mut a = Rng::new(7, Stream::Target, 0);
        let mut b = Rng::new(7, Stream::Target, 0);
        let mut c = Rng::new(7, Stream::UgvInit, 0);
        let va: Vec<u64> = (0..8).map(|_| a.next_u64()).collect();
        let vb: Vec<u64> = (0..8).map(|_| b.next_u64()).collect();
        let vc: Vec<u64> = (0..8).map(|_| c.next_u64()).collect();
        assert_eq!(va, vb);
        assert_ne!(va, vc);
    }

    #[test]
    fn uniform_in_unit_interval_with_sane_mean() {
        let mut r = Rng::new(1, Stream::Target, 0);
        let xs: Vec<f64> = (0..20000).map(|_| r.uniform()).collect();
        assert!(xs.iter().all(|x| (0.0..1.0).contains(x)));
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        assert!((mean - 0.5).abs() < 0.01, "{mean}");
        let n: Vec<f64> = (0..20000).map(|_| r.normal()).collect();
        let m = n.iter().sum::<f64>() / n.len() as f64;
        let v = n.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / n.len() as f64;
        assert!(m.abs() < 0.03 && (v - 1.0).abs() < 0.05, "{m} {v}");
    }
}
