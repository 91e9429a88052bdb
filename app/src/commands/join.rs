//! `cordon join tcp/HOST:PORT --agents SET` (or `tls/HOST:PORT --tls-ca FILE`, and
//! `--user U --password-file FILE`): run this host's agents of a run whose world is on
//! another host (`cordon run --listen`; docs/hosts.md).

use cordon::join::{join as join_run, JoinError, JoinOpts};
use cordon_bus::process::Exit;
use std::path::Path;

/// `cordon join`'s arguments.
#[derive(Debug, Clone, clap::Args)]
pub struct JoinArgs {
    /// The first host's endpoint, as given to its `cordon run --listen` (tcp/HOST:PORT).
    pub endpoint: String,
    /// The agents this host runs (ugv:20..37,uav:2; ranges inclusive): exactly the first
    /// host's --remote.
    #[arg(long)]
    pub agents: String,
    /// Give up if the first host does not answer within this (s).
    #[arg(long, default_value_t = 3.0)]
    pub timeout_s: f64,
    /// TLS (a tls/ endpoint) and user/password authentication (docs/hosts.md "Security").
    #[command(flatten)]
    pub security: cordon_bus::relay::JoinSecurity,
}

/// Join; the exit code is the gateway's.
pub fn join(a: &JoinArgs) -> Result<(), Exit> {
    let t = cordon_bus::relay::parse_endpoint(&a.endpoint).map_err(Exit::Input)?;
    a.security.check(t, "endpoint", &a.endpoint).map_err(Exit::Input)?;
    let endpoint = a.endpoint.clone();
    let bin_dir = std::env::current_exe()
        .ok()
        .and_then(|p| p.parent().map(Path::to_path_buf))
        .ok_or_else(|| Exit::Run("cannot locate the cordon binaries".into()))?;
    let opts =
        JoinOpts { bin_dir, endpoint, agents: a.agents.clone(), timeout_s: a.timeout_s, security: a.security.clone() };
    match join_run(&opts) {
        Ok(n) => {
            println!("joined the run at {}: {n} processes on this host, all ended", a.endpoint);
            Ok(())
        }
        Err(JoinError::Input(m)) => Err(Exit::Input(m)),
        Err(JoinError::Run(m)) => Err(Exit::Run(m)),
        Err(JoinError::Interrupted) => Err(Exit::Interrupted),
    }
}
