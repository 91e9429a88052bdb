//! The handshake: the joining host asks `cordon/*/hello` with its fingerprint and its
//! agents; the first host answers with the run (id, strategy, the resolved scenario)
//! or refuses, saying why.

/// What the first host tells a joining host.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Hello {
    /// The run id.
    pub run_id: String,
    /// `futex` or `events`.
    pub strategy: String,
    /// The remote agents, canonical (`AgentSet`'s Display).
    pub agents: String,
    /// The resolved scenario (TOML).
    pub scenario: String,
}

/// The joining host's request: `fingerprint\nagents`.
pub fn request(fingerprint: &str, agents: &str) -> String {
    format!("{fingerprint}\n{agents}")
}

/// Splits a request into (fingerprint, agents).
pub fn parse_request(s: &str) -> Result<(&str, &str), String> {
    s.split_once('\n').ok_or_else(|| "malformed hello request (expected fingerprint and agents)".to_string())
}

const SEP: &str = "\n---\n";

impl Hello {
    /// `run_id=..\nstrategy=..\nagents=..\n---\n<scenario>`.
    pub fn encode(&self) -> String {
        format!("run_id={}\nstrategy={}\nagents={}{SEP}{}", self.run_id, self.strategy, self.agents, self.scenario)
    }

    /// Inverse of [`Hello::encode`]; the error says what is missing.
    pub fn parse(s: &str) -> Result<Self, String> {
        let (head, scenario) = s.split_once(SEP).ok_or("hello without a scenario")?;
        let field = |k: &str| {
            head.lines()
                .find_map(|l| l.strip_prefix(k).and_then(|r| r.strip_prefix('=')))
                .map(str::to_string)
                .ok_or_else(|| format!("hello without {k}"))
        };
        Ok(Hello {
            run_id: field("run_id")?,
            strategy: field("strategy")?,
            agents: field("agents")?,
            scenario: scenario.to_string(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip() {
        let h = Hello {
            run_id: "r-1".into(),
            strategy: "futex".into(),
            agents: "ugv:1..3".into(),
            scenario: "[run]\nname = \"x\"\n---\n".into(),
        };
        assert_eq!(Hello::parse(&h.encode()).unwrap(), h);
        assert!(Hello::parse("run_id=a").is_err());
        assert_eq!(parse_request(&request("f", "ugv:1")).unwrap(), ("f", "ugv:1"));
    }
}
