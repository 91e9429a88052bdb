//! Which agents run on another host: `ugv:20..37,uav:2` (ranges inclusive).

use cordon_core::frame::{AgentId, Fleet, Kind};
use core::fmt;

/// A set of agents of a run, by fleet number, ascending.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct AgentSet {
    ids: Vec<AgentId>,
}

impl AgentSet {
    /// Parses `KIND:A..B,KIND:N,...` (KIND `ugv` or `uav`, ranges inclusive) and checks
    /// every agent against `fleet`. The error names the part that is wrong.
    pub fn parse(s: &str, fleet: &Fleet) -> Result<Self, String> {
        let mut ids = Vec::new();
        for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let (kind, range) =
                part.split_once(':').ok_or_else(|| format!("{part:?}: expected KIND:A..B or KIND:N (ugv or uav)"))?;
            let kind = match kind {
                "ugv" => Kind::Ugv,
                "uav" => Kind::Uav,
                k => return Err(format!("{part:?}: kind {k:?} is neither ugv nor uav")),
            };
            let (a, b) = range.split_once("..").unwrap_or((range, range));
            let num = |x: &str| x.trim().parse::<usize>().map_err(|_| format!("{part:?}: {x:?} is not a number"));
            let (a, b) = (num(a)?, num(b)?);
            let n = fleet.count(kind);
            if a > b || b >= n {
                return Err(format!("{part:?}: the run has {} {n} (ids 0..={})", kind.name(), n.saturating_sub(1)));
            }
            ids.extend((a..=b).map(|index| AgentId { kind, index }));
        }
        if ids.is_empty() {
            return Err(format!("{s:?}: no agent"));
        }
        ids.sort_by_key(|a| fleet.number(*a));
        ids.dedup();
        Ok(AgentSet { ids })
    }

    /// The agents, ascending by fleet number.
    pub fn agents(&self) -> &[AgentId] {
        &self.ids
    }

    /// `mask[number]`: whether the agent is in the set.
    pub fn mask(&self, fleet: &Fleet) -> Vec<bool> {
        let mut m = vec![false; fleet.len()];
        for a in &self.ids {
            m[fleet.number(*a)] = true;
        }
        m
    }

    /// Whether `a` is in the set.
    pub fn contains(&self, a: AgentId) -> bool {
        self.ids.contains(&a)
    }
}

impl fmt::Display for AgentSet {
    /// The canonical form: runs of consecutive ids as `KIND:A..B`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut first = true;
        let mut i = 0;
        while i < self.ids.len() {
            let a = self.ids[i];
            let mut j = i;
            while j + 1 < self.ids.len()
                && self.ids[j + 1].kind == a.kind
                && self.ids[j + 1].index == self.ids[j].index + 1
            {
                j += 1;
            }
            if !first {
                f.write_str(",")?;
            }
            first = false;
            let b = self.ids[j];
            if i == j {
                write!(f, "{}:{}", a.kind.name(), a.index)?;
            } else {
                write!(f, "{}:{}..{}", a.kind.name(), a.index, b.index)?;
            }
            i = j + 1;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_and_print() {
        let fleet = Fleet { n_ugv: 38, n_uav: 3 };
        let s = AgentSet::parse("uav:2, ugv:20..37", &fleet).unwrap();
        assert_eq!(s.agents().len(), 19);
        assert_eq!(s.to_string(), "ugv:20..37,uav:2");
        assert_eq!(AgentSet::parse(&s.to_string(), &fleet).unwrap(), s);
        assert_eq!(s.mask(&fleet).iter().filter(|m| **m).count(), 19);
        for bad in ["", "ugv", "car:1", "ugv:38", "ugv:5..3", "uav:x", "ugv:1..40"] {
            assert!(AgentSet::parse(bad, &fleet).is_err(), "{bad:?}");
        }
    }
}
