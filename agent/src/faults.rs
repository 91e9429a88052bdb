//! Faults injected into the real agent loop at named points, for the fault tests (the
//! hidden `--fault` flag of `cordon-agent`; never used in a real run).
//!
//! | fault | where | behaviour |
//! | --- | --- | --- |
//! | `never` | before any port | exits at once |
//! | `ignore-term` | start | ignores SIGTERM (the launcher must SIGKILL it) |
//! | `hang` | after the ready announcement | never reads a frame, never answers |
//! | `crash-at:N` | on receiving frame N | SIGKILLs itself |
//! | `nan:N` | the control, from tick N | sends NaN |
//! | `too-fast:N` | the control, from tick N | sends 1000 x the computed command |
//! | `other-id:N` | after each control | also publishes a control claiming to be fleet number N |
//! | `slow:US` | before each control | sleeps US microseconds more (a slow agent, `--clock real`) |

use std::str::FromStr;

/// One injected fault (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fault {
    Never,
    IgnoreTerm,
    Hang,
    CrashAt(u64),
    Nan(u64),
    TooFast(u64),
    OtherId(u32),
    Slow(u64),
}

impl FromStr for Fault {
    type Err = String;

    /// `MODE[:ARG]`, e.g. `crash-at:1200`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (mode, arg) = s.split_once(':').unwrap_or((s, "0"));
        let n = || arg.parse::<u64>().map_err(|_| format!("--fault {s:?}: {arg:?} is not a number"));
        Ok(match mode {
            "never" => Fault::Never,
            "ignore-term" => Fault::IgnoreTerm,
            "hang" => Fault::Hang,
            "crash-at" => Fault::CrashAt(n()?),
            "nan" => Fault::Nan(n()?),
            "too-fast" => Fault::TooFast(n()?),
            "other-id" => Fault::OtherId(u32::try_from(n()?).map_err(|_| format!("--fault {s:?}: id too large"))?),
            "slow" => Fault::Slow(n()?),
            _ => {
                return Err(format!(
                "--fault {s:?}: allowed never, ignore-term, hang, crash-at:N, nan:N, too-fast:N, other-id:N, slow:US"
            ))
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_every_mode() {
        assert_eq!("crash-at:1200".parse(), Ok(Fault::CrashAt(1200)));
        assert_eq!("nan".parse(), Ok(Fault::Nan(0)));
        assert_eq!("other-id:7".parse(), Ok(Fault::OtherId(7)));
        assert_eq!("hang".parse(), Ok(Fault::Hang));
        assert_eq!("slow:250000".parse(), Ok(Fault::Slow(250_000)));
        assert!("crash-at:x".parse::<Fault>().is_err());
        assert!("sleepy".parse::<Fault>().is_err());
    }
}
