//! The gateway's endpoints: `tcp/HOST:PORT` (plain) or `tls/HOST:PORT` (Zenoh's TLS
//! transport, docs/hosts.md "Security"). One parser for `cordon run --listen`,
//! `cordon join` and `cordon-gateway`.

/// The transport an endpoint names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Transport {
    /// `tcp/`: plain TCP, no encryption.
    Tcp,
    /// `tls/`: TLS 1.3 over TCP (certificate files needed, [`super::security`]).
    Tls,
}

impl Transport {
    /// `tcp` or `tls`.
    pub fn prefix(self) -> &'static str {
        match self {
            Transport::Tcp => "tcp",
            Transport::Tls => "tls",
        }
    }
}

/// Checks `tcp/HOST:PORT` or `tls/HOST:PORT` (the error quotes the endpoint).
pub fn parse_endpoint(e: &str) -> Result<Transport, String> {
    const FORM: &str = "expected tcp/HOST:PORT or tls/HOST:PORT";
    let (t, rest) = if let Some(r) = e.strip_prefix("tcp/") {
        (Transport::Tcp, r)
    } else if let Some(r) = e.strip_prefix("tls/") {
        (Transport::Tls, r)
    } else {
        return Err(format!("{e:?}: {FORM}"));
    };
    match rest.rsplit_once(':') {
        Some((host, port)) if !host.is_empty() && port.parse::<u16>().is_ok() => Ok(t),
        _ => Err(format!("{e:?}: {FORM} with a port 0..=65535")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn endpoints() {
        assert_eq!(parse_endpoint("tcp/127.0.0.1:7447"), Ok(Transport::Tcp));
        assert_eq!(parse_endpoint("tls/host.lan:7447"), Ok(Transport::Tls));
        assert!(parse_endpoint("udp/127.0.0.1:1").is_err());
        assert!(parse_endpoint("tcp/:1").is_err());
        assert!(parse_endpoint("tls/h:99999").is_err());
    }
}
