//! The law registry: names to laws, and the check of `ugv.controller`,
//! `uav.controller` and every law's own keys (`[ugv.<law>] key = number`), which core's
//! scenario parser keeps as written (`Scenario::laws`) because only this crate knows
//! the laws. Errors are [`ScenarioError`]s naming the file and key (exit code 2).

use std::collections::BTreeMap;
use std::sync::Arc;

use cordon_core::frame::Kind;
use cordon_core::model::Model;
use cordon_core::scenario::check::{Bound, Check, Range};
use cordon_core::scenario::{Scenario, ScenarioError};

use super::{builtin_laws, Law, MakeUav, MakeUgv, Spec, UavLaw, UgvLaw};

/// One of a law's own keys: a number in a range, with a default.
#[derive(Debug, Clone, Copy)]
pub struct LawKey {
    pub name: &'static str,
    /// What it is, with its unit (README lists it).
    pub doc: &'static str,
    pub default: f64,
    pub lo: Bound,
    pub hi: Bound,
}

/// A law's own keys, resolved: every declared key, from the scenario or its default.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Keys(BTreeMap<&'static str, f64>);

impl Keys {
    /// The value of a declared key; NaN for a name the law did not declare (a bug of
    /// the law, which its own tests catch).
    pub fn get(&self, name: &str) -> f64 {
        self.0.get(name).copied().unwrap_or(f64::NAN)
    }
}

/// What a law's constructor is given: the model (shared by every agent) and its keys.
#[derive(Debug, Clone, Copy)]
pub struct LawCtx<'a> {
    pub model: &'a Arc<Model>,
    pub keys: &'a Keys,
}

/// The laws by name. [`Registry::builtin`] holds `paper`, `local` and `dnf`;
/// [`Registry::register`] adds one from outside the crate (a test, another binary).
#[derive(Debug, Clone)]
pub struct Registry {
    laws: Vec<Law>,
}

impl Default for Registry {
    fn default() -> Self {
        Registry::builtin()
    }
}

impl Law {
    fn kind(&self) -> Kind {
        match self {
            Law::Ugv(_) => Kind::Ugv,
            Law::Uav(_) => Kind::Uav,
        }
    }

    fn name(&self) -> &'static str {
        match self {
            Law::Ugv(s) => s.name,
            Law::Uav(s) => s.name,
        }
    }

    fn messages(&self) -> bool {
        match self {
            Law::Ugv(s) => s.messages,
            Law::Uav(s) => s.messages,
        }
    }

    fn keys(&self) -> &'static [LawKey] {
        match self {
            Law::Ugv(s) => s.keys,
            Law::Uav(s) => s.keys,
        }
    }
}

impl Registry {
    /// The built-in laws (`crate::laws::builtin!`).
    pub fn builtin() -> Self {
        Registry { laws: builtin_laws() }
    }

    /// Adds a law, replacing any of the same kind and name.
    pub fn register(&mut self, law: Law) {
        self.laws.retain(|l| !(l.kind() == law.kind() && l.name() == law.name()));
        self.laws.push(law);
    }

    /// Adds a UGV law.
    pub fn register_ugv(&mut self, name: &'static str, keys: &'static [LawKey], make: MakeUgv) {
        self.register(Law::Ugv(Spec { name, keys, messages: false, make }));
    }

    /// Adds a UAV law.
    pub fn register_uav(&mut self, name: &'static str, keys: &'static [LawKey], make: MakeUav) {
        self.register(Law::Uav(Spec { name, keys, messages: false, make }));
    }

    /// The names of one kind's laws, in registration order.
    pub fn names(&self, kind: Kind) -> Vec<&'static str> {
        self.laws.iter().filter(|l| l.kind() == kind).map(Law::name).collect()
    }

    fn find(&self, kind: Kind, name: &str) -> Option<&Law> {
        self.laws.iter().find(|l| l.kind() == kind && l.name() == name)
    }

    /// Checks `ugv.controller`, `uav.controller` and every `[ugv.<law>]` /
    /// `[uav.<law>]` table of `s` (read from `file`), and fills in the chosen laws'
    /// defaults (so `resolved.toml` holds every key in force).
    pub fn resolve(&self, s: &mut Scenario, file: &str) -> Result<(), ScenarioError> {
        let err = |key: String, message: String| ScenarioError { file: file.to_string(), key, message };
        for kind in [Kind::Ugv, Kind::Uav] {
            let chosen = controller(s, kind);
            if self.find(kind, chosen).is_none() {
                let key = format!("{}.controller", kind.name());
                return Err(err(key, format!("{chosen:?}: no such controller; allowed {}", self.allowed(kind))));
            }
        }
        for (key, table) in &s.laws {
            let (kind, law) = self.law_of_table(key).map_err(|m| err(key.clone(), m))?;
            for (k, v) in table {
                let spec = law.keys().iter().find(|d| d.name == k.as_str()).ok_or_else(|| {
                    let names: Vec<&str> = law.keys().iter().map(|d| d.name).collect();
                    let allowed = if names.is_empty() { "none".to_string() } else { names.join(", ") };
                    err(
                        format!("{key}.{k}"),
                        format!("unknown key of the {} law {:?}; allowed: {allowed}", kind.name(), law.name()),
                    )
                })?;
                value(spec, v).map_err(|m| err(format!("{key}.{k}"), m))?;
            }
        }
        for kind in [Kind::Ugv, Kind::Uav] {
            let name = controller(s, kind).to_string();
            let Some(law) = self.find(kind, &name) else { continue };
            // a law that talks to its neighbours: the run relays messages
            s.comm.messages |= law.messages();
            if law.keys().is_empty() {
                continue;
            }
            let table = s.laws.entry(format!("{}.{name}", kind.name())).or_default();
            for d in law.keys() {
                table.entry(d.name.to_string()).or_insert(toml::Value::Float(d.default));
            }
        }
        Ok(())
    }

    /// The UGV law `s.ugv.controller` names, built for one agent.
    pub fn ugv(&self, model: &Arc<Model>) -> Result<Box<dyn UgvLaw>, ScenarioError> {
        match self.chosen(model, Kind::Ugv)? {
            (Law::Ugv(spec), keys) => Ok((spec.make)(&LawCtx { model, keys: &keys })),
            _ => Err(self.missing(model, Kind::Ugv)),
        }
    }

    /// The UAV law `s.uav.controller` names, built for one agent.
    pub fn uav(&self, model: &Arc<Model>) -> Result<Box<dyn UavLaw>, ScenarioError> {
        match self.chosen(model, Kind::Uav)? {
            (Law::Uav(spec), keys) => Ok((spec.make)(&LawCtx { model, keys: &keys })),
            _ => Err(self.missing(model, Kind::Uav)),
        }
    }

    /// The chosen law of `kind` and its keys; the scenario is checked first (it may
    /// not have been, e.g. one parsed in a test or replayed from a run.bin).
    fn chosen(&self, model: &Model, kind: Kind) -> Result<(Law, Keys), ScenarioError> {
        let mut s = model.scenario.clone();
        self.resolve(&mut s, &model.scenario.run.name)?;
        let name = controller(&s, kind);
        let law = *self.find(kind, name).ok_or_else(|| self.missing(model, kind))?;
        let table = s.laws.get(&format!("{}.{name}", kind.name()));
        let mut keys = Keys::default();
        for d in law.keys() {
            let v = table.and_then(|t| t.get(d.name)).map_or(Ok(d.default), |v| value(d, v));
            keys.0.insert(d.name, v.unwrap_or(d.default));
        }
        Ok((law, keys))
    }

    fn missing(&self, model: &Model, kind: Kind) -> ScenarioError {
        ScenarioError {
            file: model.scenario.run.name.clone(),
            key: format!("{}.controller", kind.name()),
            message: format!("no such controller; allowed {}", self.allowed(kind)),
        }
    }

    fn allowed(&self, kind: Kind) -> String {
        self.names(kind).iter().map(|n| format!("{n:?}")).collect::<Vec<_>>().join(", ")
    }

    fn law_of_table(&self, key: &str) -> Result<(Kind, &Law), String> {
        let (sec, name) = key.split_once('.').unwrap_or((key, ""));
        let kind = if sec == Kind::Ugv.name() { Kind::Ugv } else { Kind::Uav };
        self.find(kind, name).map(|l| (kind, l)).ok_or_else(|| {
            format!("no {} controller {name:?} to take these keys; allowed {}", kind.name(), self.allowed(kind))
        })
    }
}

fn controller(s: &Scenario, kind: Kind) -> &str {
    match kind {
        Kind::Ugv => &s.ugv.controller,
        Kind::Uav => &s.uav.controller,
    }
}

/// A law key's value: a number (integer or float) in the declared range.
fn value(d: &LawKey, v: &toml::Value) -> Result<f64, String> {
    let x = match v {
        toml::Value::Float(f) => *f,
        toml::Value::Integer(i) => *i as f64,
        other => return Err(format!("expected a number, found {}", other.type_str())),
    };
    Range(d.lo, d.hi).check(&x)?;
    Ok(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use cordon_core::scenario::parse;

    const PAPER: &str =
        "[area]\ncolumns = 4\ncolumn_width = 375.0\nheight = 1500.0\n[ugv]\ncount = 38\n[uav]\ncount = 3\n";

    fn resolve(set: &[&str]) -> Result<Scenario, ScenarioError> {
        let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
        let mut s = parse(PAPER, "p.toml", "p", &set).unwrap();
        Registry::builtin().resolve(&mut s, "p.toml").map(|()| s)
    }

    #[test]
    fn unknown_laws_and_keys_are_named_with_what_is_allowed() {
        let e = resolve(&["ugv.controller=\"dfn\""]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "p.toml: ugv.controller: \"dfn\": no such controller; allowed \"paper\", \"local\", \"dnf\", \"consensus\""
        );
        let e = resolve(&["uav.controller=\"dnf\""]).unwrap_err();
        assert_eq!((e.key.as_str(), e.message.contains("\"paper\", \"local\"")), ("uav.controller", true), "{e}");
        let e = resolve(&["ugv.controller=\"dnf\"", "ugv.dnf.gain=0"]).unwrap_err();
        assert_eq!(e.to_string(), "p.toml: ugv.dnf.gain: 0 is out of range: allowed (0, 1000000]");
        let e = resolve(&["ugv.dnf.gian=1"]).unwrap_err();
        assert_eq!(e.to_string(), "p.toml: ugv.dnf.gian: unknown key of the ugv law \"dnf\"; allowed: gain, k");
        let e = resolve(&["ugv.dnf.k=\"four\""]).unwrap_err();
        assert_eq!((e.key.as_str(), e.message.as_str()), ("ugv.dnf.k", "expected a number, found string"));
        let e = resolve(&["ugv.nope.x=1"]).unwrap_err();
        assert_eq!(e.key, "ugv.nope", "{e}");
        assert!(resolve(&["ugv.paper.x=1"]).unwrap_err().message.contains("allowed: none"));
    }

    #[test]
    fn the_chosen_laws_defaults_are_filled_in_and_used() {
        let s = resolve(&["ugv.controller=\"dnf\"", "ugv.dnf.k=8"]).unwrap();
        let t = &s.laws["ugv.dnf"];
        assert_eq!((t.get("k"), t.get("gain")), (Some(&toml::Value::Integer(8)), Some(&toml::Value::Float(0.5))));
        assert!(resolve(&[]).unwrap().laws.is_empty(), "the paper laws have no keys of their own");
        let model = Arc::new(Model::new(&s).unwrap());
        let (_, keys) = Registry::builtin().chosen(&model, Kind::Ugv).unwrap();
        assert_eq!((keys.get("k"), keys.get("gain"), keys.get("nope").is_nan()), (8.0, 0.5, true));
        assert!(!Registry::builtin().ugv(&model).unwrap().needs_globals());
        assert!(Registry::builtin().uav(&model).unwrap().needs_globals());
    }

    #[test]
    fn comm_nav_local_is_the_paper_law_in_local_mode() {
        let s = resolve(&["comm.nav=\"local\""]).unwrap();
        let model = Arc::new(Model::new(&s).unwrap());
        let r = Registry::builtin();
        assert!(!r.ugv(&model).unwrap().needs_globals() && !r.uav(&model).unwrap().needs_globals());
        let central = Arc::new(Model::new(&resolve(&[]).unwrap()).unwrap());
        assert!(r.ugv(&central).unwrap().needs_globals() && r.uav(&central).unwrap().needs_globals());
        let local = Arc::new(Model::new(&resolve(&["ugv.controller=\"local\""]).unwrap()).unwrap());
        assert!(!r.ugv(&local).unwrap().needs_globals() && r.uav(&local).unwrap().needs_globals());
    }
}
