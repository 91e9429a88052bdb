//! The gateway's security flags (docs/hosts.md "Security"): TLS certificates and
//! user/password authentication of the Zenoh session. Declared once here, flattened
//! into `cordon run` / `cordon join` and `cordon-gateway home` / `join`, checked by
//! both before anything starts (a missing or unreadable file: the error names the flag
//! and the file, exit 2) and passed through by [`ListenSecurity::args`] /
//! [`JoinSecurity::args`]. No password is ever an argument: it is read from a file.

use std::ffi::OsString;
use std::path::{Path, PathBuf};

use super::endpoint::Transport;

/// A certificate, key or dictionary larger than this is not one (bytes).
const MAX_FILE_BYTES: u64 = 1 << 20;

/// The listening side's (first host's) security flags.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct ListenSecurity {
    /// With a tls/ endpoint: this host's certificate (PEM; its subject alternative names
    /// must include the HOST the other host connects to).
    #[arg(long, value_name = "FILE")]
    pub tls_cert: Option<PathBuf>,
    /// With a tls/ endpoint: the private key of --tls-cert (PEM: PKCS#8, RSA or EC).
    #[arg(long, value_name = "FILE")]
    pub tls_key: Option<PathBuf>,
    /// Require user/password authentication of the joining host: a file of
    /// `user:password` lines (at least one).
    #[arg(long, value_name = "FILE")]
    pub auth_file: Option<PathBuf>,
}

/// The joining side's (other host's) security flags.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct JoinSecurity {
    /// With a tls/ endpoint: the certificate (PEM) of the authority that signed the
    /// first host's --tls-cert.
    #[arg(long, value_name = "FILE")]
    pub tls_ca: Option<PathBuf>,
    /// The user to authenticate as (a line of the first host's --auth-file).
    #[arg(long, value_name = "USER", requires = "password_file")]
    pub user: Option<String>,
    /// A file holding --user's password (its first line; never on the command line).
    #[arg(long, value_name = "FILE", requires = "user")]
    pub password_file: Option<PathBuf>,
}

/// Reads a small text file; the error names the flag and the file.
fn read_text(flag: &str, path: &Path) -> Result<String, String> {
    let fail = |why: String| format!("{flag} {}: {why}", path.display());
    let len = std::fs::metadata(path).map_err(|e| fail(format!("cannot read: {e}")))?.len();
    if len > MAX_FILE_BYTES {
        return Err(fail(format!("{len} bytes: too large (at most {MAX_FILE_BYTES})")));
    }
    let bytes = std::fs::read(path).map_err(|e| fail(format!("cannot read: {e}")))?;
    String::from_utf8(bytes).map_err(|_| fail("not a text file".into()))
}

/// Reads a PEM file holding a block whose label contains `what` (CERTIFICATE, PRIVATE KEY).
fn check_pem(flag: &str, path: &Path, what: &str) -> Result<(), String> {
    let text = read_text(flag, path)?;
    if text.lines().any(|l| l.starts_with("-----BEGIN ") && l.contains(what)) {
        Ok(())
    } else {
        Err(format!("{flag} {}: not a PEM file with a {what} (no -----BEGIN ...{what}----- line)", path.display()))
    }
}

/// The number of users of a `user:password` dictionary, checked like Zenoh reads it
/// (each line trimmed, empty lines skipped, split at the first `:`, neither side empty).
pub fn check_dictionary(text: &str) -> Result<usize, String> {
    let mut n = 0;
    for (i, l) in text.lines().enumerate() {
        let line = l.trim();
        if line.is_empty() {
            continue;
        }
        match line.split_once(':') {
            Some((u, p)) if !u.trim().is_empty() && !p.trim().is_empty() => n += 1,
            _ => return Err(format!("line {}: expected user:password (neither empty)", i + 1)),
        }
    }
    if n == 0 {
        // Zenoh takes an empty dictionary as "no authentication": refuse it
        return Err("no user:password line (an empty dictionary would turn authentication off)".into());
    }
    Ok(n)
}

/// A tls/ endpoint's missing flags, or flags given for a tcp/ endpoint.
fn check_transport(t: Transport, ep_flag: &str, ep: &str, tls: &[(&str, bool)]) -> Result<(), String> {
    match t {
        Transport::Tls => {
            let missing: Vec<&str> = tls.iter().filter(|(_, given)| !given).map(|(f, _)| *f).collect();
            if missing.is_empty() {
                Ok(())
            } else {
                Err(format!("{ep_flag} {ep}: a tls/ endpoint needs {} FILE", missing.join(" FILE and ")))
            }
        }
        Transport::Tcp => match tls.iter().find(|(_, given)| *given) {
            Some((f, _)) => Err(format!("{f}: only with a tls/ endpoint ({ep_flag} {ep} is plain TCP)")),
            None => Ok(()),
        },
    }
}

fn push(args: &mut Vec<OsString>, flag: &str, v: &Option<PathBuf>) {
    if let Some(p) = v {
        args.push(flag.into());
        args.push(p.into());
    }
}

impl ListenSecurity {
    /// Checks the flags against the endpoint (`ep_flag ep`: e.g. `--listen tls/..`) and
    /// reads every file given.
    pub fn check(&self, t: Transport, ep_flag: &str, ep: &str) -> Result<(), String> {
        let tls = [("--tls-cert", self.tls_cert.is_some()), ("--tls-key", self.tls_key.is_some())];
        check_transport(t, ep_flag, ep, &tls)?;
        if let Some(p) = &self.tls_cert {
            check_pem("--tls-cert", p, "CERTIFICATE")?;
        }
        if let Some(p) = &self.tls_key {
            check_pem("--tls-key", p, "PRIVATE KEY")?;
        }
        if let Some(p) = &self.auth_file {
            check_dictionary(&read_text("--auth-file", p)?).map_err(|e| format!("--auth-file {}: {e}", p.display()))?;
        }
        Ok(())
    }

    /// The same flags for `cordon-gateway home`.
    pub fn args(&self) -> Vec<OsString> {
        let mut a = Vec::new();
        push(&mut a, "--tls-cert", &self.tls_cert);
        push(&mut a, "--tls-key", &self.tls_key);
        push(&mut a, "--auth-file", &self.auth_file);
        a
    }
}

impl JoinSecurity {
    /// Checks the flags against the endpoint and reads every file given; returns the
    /// credentials (user, password: the password file's first line, trimmed).
    pub fn check(&self, t: Transport, ep_flag: &str, ep: &str) -> Result<Option<(String, String)>, String> {
        check_transport(t, ep_flag, ep, &[("--tls-ca", self.tls_ca.is_some())])?;
        if let Some(p) = &self.tls_ca {
            check_pem("--tls-ca", p, "CERTIFICATE")?;
        }
        let (Some(user), Some(file)) = (&self.user, &self.password_file) else {
            return Ok(None);
        };
        if user.trim().is_empty() || user.contains(':') || user.trim() != user {
            return Err(format!("--user {user:?}: not empty, no ':' and no surrounding spaces"));
        }
        let text = read_text("--password-file", file)?;
        let password = text.lines().next().unwrap_or("").trim().to_string();
        if password.is_empty() {
            return Err(format!("--password-file {}: empty (the password is its first line)", file.display()));
        }
        Ok(Some((user.clone(), password)))
    }

    /// The same flags for `cordon-gateway join`.
    pub fn args(&self) -> Vec<OsString> {
        let mut a = Vec::new();
        push(&mut a, "--tls-ca", &self.tls_ca);
        if let Some(u) = &self.user {
            a.push("--user".into());
            a.push(u.into());
        }
        push(&mut a, "--password-file", &self.password_file);
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dictionaries() {
        assert_eq!(check_dictionary("a:b\n\n c : d \n"), Ok(2));
        assert!(check_dictionary("a:b\nnocolon\n").unwrap_err().starts_with("line 2"));
        assert!(check_dictionary("a:\n").is_err());
        assert!(check_dictionary("\n  \n").is_err());
    }

    #[test]
    fn tls_needs_its_files_and_tcp_refuses_them() {
        let none = ListenSecurity::default();
        let e = none.check(Transport::Tls, "--listen", "tls/h:1").unwrap_err();
        assert!(e.contains("--tls-cert FILE and --tls-key FILE"), "{e}");
        assert!(none.check(Transport::Tcp, "--listen", "tcp/h:1").is_ok());
        let ca = JoinSecurity { tls_ca: Some("/nonexistent/ca.pem".into()), ..Default::default() };
        assert!(ca.check(Transport::Tcp, "--connect", "tcp/h:1").unwrap_err().starts_with("--tls-ca: only"));
        let e = ca.check(Transport::Tls, "--connect", "tls/h:1").unwrap_err();
        assert!(e.starts_with("--tls-ca /nonexistent/ca.pem: cannot read"), "{e}");
    }
}
