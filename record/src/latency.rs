//! Tick latencies of a whole run in constant memory: a log-linear histogram (exact
//! microseconds below 128 us, then 64 buckets per octave, under 1.1 % error), so a
//! run of a million ticks keeps 8 KB instead of every sample.

use std::time::Duration;

use crate::output::Latency;

/// Exact microseconds below this.
const LINEAR: u64 = 128;
/// Buckets per octave above [`LINEAR`].
const SUB: u64 = 64;
/// Octaves above [`LINEAR`] (up to 2^40 us, about 12 days).
const OCTAVES: u64 = 33;

/// A histogram of durations (see the module docs).
#[derive(Debug, Clone)]
pub struct Histogram {
    counts: Vec<u64>,
    n: u64,
    max_us: f64,
}

impl Default for Histogram {
    fn default() -> Self {
        Histogram { counts: vec![0; (LINEAR + SUB * OCTAVES) as usize], n: 0, max_us: 0.0 }
    }
}

/// The bucket of `us` microseconds, and back the bucket's middle.
fn bucket(us: u64) -> usize {
    if us < LINEAR {
        return us as usize;
    }
    let octave = 63 - u64::from(us.leading_zeros()) - LINEAR.trailing_zeros() as u64;
    let base = LINEAR << octave;
    let sub = (us - base) * SUB / base;
    ((LINEAR + octave * SUB + sub) as usize).min((LINEAR + SUB * OCTAVES - 1) as usize)
}

fn middle(b: usize) -> f64 {
    let b = b as u64;
    if b < LINEAR {
        return b as f64;
    }
    let (octave, sub) = ((b - LINEAR) / SUB, (b - LINEAR) % SUB);
    let base = (LINEAR << octave) as f64;
    base + (sub as f64 + 0.5) * base / SUB as f64
}

impl Histogram {
    pub fn record(&mut self, d: Duration) {
        let us = d.as_secs_f64() * 1e6;
        self.counts[bucket(us as u64)] += 1;
        self.n += 1;
        self.max_us = self.max_us.max(us);
    }

    /// How many durations were recorded.
    pub fn len(&self) -> u64 {
        self.n
    }

    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// The `p`-quantile (0..=1) in microseconds: the middle of its bucket.
    pub fn quantile_us(&self, p: f64) -> f64 {
        if self.n == 0 {
            return 0.0;
        }
        let rank = ((self.n - 1) as f64 * p).round() as u64;
        let mut seen = 0;
        for (b, &c) in self.counts.iter().enumerate() {
            seen += c;
            if seen > rank {
                return middle(b).min(self.max_us);
            }
        }
        self.max_us
    }

    /// p50, p99 and the exact maximum.
    pub fn summary(&self) -> Latency {
        Latency { p50: self.quantile_us(0.5), p99: self.quantile_us(0.99), max: self.max_us }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_are_within_one_bucket_of_the_sorted_samples() {
        let mut h = Histogram::default();
        let mut v: Vec<u64> = (0..10_000u64).map(|i| (i * 7919) % 50_000 + 3).collect();
        for &us in &v {
            h.record(Duration::from_micros(us));
        }
        v.sort_unstable();
        for p in [0.0, 0.5, 0.9, 0.99, 1.0] {
            let want = v[((v.len() - 1) as f64 * p).round() as usize] as f64;
            let got = h.quantile_us(p);
            assert!((got - want).abs() <= want * 0.011 + 1.0, "p{p}: {got} vs {want}");
        }
        assert_eq!(h.summary().max, *v.last().unwrap() as f64);
        assert_eq!(Histogram::default().summary(), Latency { p50: 0.0, p99: 0.0, max: 0.0 });
        // every bucket maps back into itself
        for us in [0u64, 1, 127, 128, 129, 255, 256, 1000, 123_456, u64::MAX / 2] {
            let b = bucket(us);
            assert!(b < h.counts.len());
            if us < 1 << 40 {
                assert_eq!(bucket(middle(b) as u64), b, "{us}");
            }
        }
    }
}
