//! What a receiver dropped: samples that failed validation against the run's shape
//! (`wire::WireError`) or came from a publisher the run never registered. Counted per
//! topic, reported to the world (controls and globals carry the count) and from there
//! in `summary.faults`; logged at `warn` for the first of each topic and every 1000th.

use crate::names::Topic;

/// Why a sample was dropped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Why {
    /// Not from the publisher the run registered for this topic.
    Unregistered,
    /// Well addressed but not a valid message of this run (lengths, ids, phase, NaN).
    Malformed,
}

/// Per-topic counts of dropped samples.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Dropped {
    /// Indexed like [`Topic::ALL`].
    counts: [u32; Topic::ALL.len()],
}

impl Dropped {
    /// Count one dropped sample of `topic`; `what` says why (for the log).
    pub fn note(&mut self, topic: Topic, why: Why, what: &dyn std::fmt::Display) {
        let i = Topic::ALL.iter().position(|t| *t == topic).unwrap_or(0);
        self.counts[i] = self.counts[i].saturating_add(1);
        let n = self.counts[i];
        if n == 1 || n.is_multiple_of(1000) {
            let why = match why {
                Why::Unregistered => "not from its registered publisher",
                Why::Malformed => "malformed",
            };
            tracing::warn!("dropped a {} sample ({n} so far): {why}: {what}", topic.suffix());
        }
    }

    /// Dropped samples of one topic.
    pub fn of(&self, topic: Topic) -> u32 {
        Topic::ALL.iter().position(|t| *t == topic).map_or(0, |i| self.counts[i])
    }

    /// All dropped samples.
    pub fn total(&self) -> u32 {
        self.counts.iter().fold(0u32, |a, b| a.saturating_add(*b))
    }

    /// Add another receiver's counts.
    pub fn merge(&mut self, other: &Dropped) {
        for (a, b) in self.counts.iter_mut().zip(&other.counts) {
            *a = a.saturating_add(*b);
        }
    }

    /// `frame 3, globals 1` (topics with drops only), or `none`.
    pub fn describe(&self) -> String {
        let parts: Vec<String> = Topic::ALL
            .iter()
            .zip(&self.counts)
            .filter(|(_, n)| **n > 0)
            .map(|(t, n)| format!("{} {n}", t.suffix()))
            .collect();
        if parts.is_empty() {
            "none".into()
        } else {
            parts.join(", ")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_per_topic() {
        let mut d = Dropped::default();
        d.note(Topic::Frame, Why::Malformed, &"x");
        d.note(Topic::Frame, Why::Unregistered, &"y");
        d.note(Topic::Goals, Why::Malformed, &"z");
        assert_eq!((d.of(Topic::Frame), d.of(Topic::Goals), d.total()), (2, 1, 3));
        assert_eq!(d.describe(), "frame 2, goals 1");
        assert_eq!(Dropped::default().describe(), "none");
    }
}
