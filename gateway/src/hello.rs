//! The handshake: the joining host asks `cordon/*/hello` with its fingerprint, its
//! agents and its Zenoh id; the first host answers with the run (id, strategy, the
//! resolved scenario, the run's token: `token.rs`) or refuses, saying why. It accepts
//! one joining host per run (a repeated request of the same Zenoh id gets the same
//! answer; any other is refused).

/// What the first host tells a joining host.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Hello {
    /// The run id.
    pub run_id: String,
    /// `futex` or `events`.
    pub strategy: String,
    /// The remote agents, canonical (`AgentSet`'s Display).
    pub agents: String,
    /// The run's token (hex), attached to every relayed sample.
    pub token: String,
    /// The resolved scenario (TOML).
    pub scenario: String,
}

/// What a joining host asks with.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Request<'a> {
    /// Its layout fingerprint (`cordon_bus::relay::fingerprint`).
    pub fingerprint: &'a str,
    /// Its `--agents`.
    pub agents: &'a str,
    /// Its Zenoh session id.
    pub zid: &'a str,
}

impl Request<'_> {
    /// `fingerprint\nagents\nzid`.
    pub fn encode(&self) -> String {
        format!("{}\n{}\n{}", self.fingerprint, self.agents, self.zid)
    }
}

/// Inverse of [`Request::encode`].
pub fn parse_request(s: &str) -> Result<Request<'_>, String> {
    let mut l = s.splitn(3, '\n');
    match (l.next(), l.next(), l.next()) {
        (Some(fingerprint), Some(agents), Some(zid)) => Ok(Request { fingerprint, agents, zid }),
        _ => Err("malformed hello request (expected fingerprint, agents and Zenoh id)".to_string()),
    }
}

const SEP: &str = "\n---\n";

impl Hello {
    /// `run_id=..\nstrategy=..\nagents=..\ntoken=..\n---\n<scenario>`.
    pub fn encode(&self) -> String {
        format!(
            "run_id={}\nstrategy={}\nagents={}\ntoken={}{SEP}{}",
            self.run_id, self.strategy, self.agents, self.token, self.scenario
        )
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
            token: field("token")?,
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
            token: "00ff".into(),
            scenario: "[run]\nname = \"x\"\n---\n".into(),
        };
        assert_eq!(Hello::parse(&h.encode()).unwrap(), h);
        assert!(Hello::parse("run_id=a").is_err());
        let r = Request { fingerprint: "f", agents: "ugv:1", zid: "abc" };
        assert_eq!(parse_request(&r.encode()).unwrap(), r);
        assert!(parse_request("f\nugv:1").is_err());
    }
}
