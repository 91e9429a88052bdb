//! What every process of a run shares beyond the wire: SIGINT / SIGTERM as a flag, pid
//! liveness, and the one way a binary reports how it ended (exit code 2 for bad input,
//! 1 for a failed run, 130 when stopped by a signal).

use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

static STOP: AtomicBool = AtomicBool::new(false);

extern "C" fn on_signal(_: libc::c_int) {
    STOP.store(true, Ordering::SeqCst);
}

/// Turn SIGINT and SIGTERM into [`stop_requested`] (idempotent): a run stops cleanly at
/// the end of its current tick.
pub fn install_signal_handlers() {
    // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
    unsafe {
        let mut sa: libc::sigaction = std::mem::zeroed();
        sa.sa_sigaction = on_signal as *const () as usize;
        sa.sa_flags = libc::SA_RESTART;
        libc::sigemptyset(&mut sa.sa_mask);
        libc::sigaction(libc::SIGINT, &sa, std::ptr::null_mut());
        libc::sigaction(libc::SIGTERM, &sa, std::ptr::null_mut());
    }
}

/// Whether a stop was asked for.
pub fn stop_requested() -> bool {
    STOP.load(Ordering::SeqCst)
}

/// Whether process `pid` still exists and is not a zombie (a killed child that its
/// parent has not reaped yet counts as dead).
pub fn alive(pid: u32) -> bool {
    if pid == 0 {
        return false;
    }
    // SAFETY: signal 0 only checks for existence and permission.
    let r = unsafe { libc::kill(pid as libc::pid_t, 0) };
    let exists = r == 0 || std::io::Error::last_os_error().raw_os_error() == Some(libc::EPERM);
    if !exists {
        return false;
    }
    match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        Ok(stat) => stat.rfind(')').and_then(|i| stat[i + 1..].split_whitespace().next()) != Some("Z"),
        Err(_) => exists,
    }
}

/// Open files the world or the coordinator of a run of `agents` agent processes may
/// hold: iceoryx2 keeps a descriptor open for every shared-memory segment it maps and
/// every connection. The world holds about 3 per agent (its control subscriber's
/// connection to the agent and the agent's data segment, the frame publisher's
/// connection to the agent) plus ~80: 211 at the paper's 41 agents. It held 5 per agent
/// while agents announced on `lifecycle` with a publisher of their own (294 at 41; at
/// 4,144 agents it ran out of a limit of 20,000 and connections failed with "Unable to
/// establish connection"); see `crate::lifecycle`.
pub fn open_files_needed(agents: usize) -> u64 {
    4 * agents as u64 + 512
}

/// Raise this process's soft limit of open files (`RLIMIT_NOFILE`) to `need`, and the
/// hard limit too where the process may (root); without that, the soft limit goes to the
/// hard one. An error when the hard limit stays below `need`, saying how to raise it.
pub fn raise_open_files(need: u64) -> Result<(), String> {
    let mut r = libc::rlimit { rlim_cur: 0, rlim_max: 0 };
    // SAFETY: getrlimit/setrlimit only read and write the struct passed.
    if unsafe { libc::getrlimit(libc::RLIMIT_NOFILE, &mut r) } != 0 {
        return Err(format!("reading the open-file limit: {}", std::io::Error::last_os_error()));
    }
    if r.rlim_cur >= need {
        return Ok(());
    }
    let both = libc::rlimit { rlim_cur: need, rlim_max: r.rlim_max.max(need) };
    if unsafe { libc::setrlimit(libc::RLIMIT_NOFILE, &both) } == 0 {
        return Ok(());
    }
    let soft = libc::rlimit { rlim_cur: r.rlim_max, rlim_max: r.rlim_max };
    let raised = unsafe { libc::setrlimit(libc::RLIMIT_NOFILE, &soft) } == 0;
    if raised && r.rlim_max >= need {
        return Ok(());
    }
    Err(format!(
        "this run needs about {need} open files in one process (iceoryx2 holds a descriptor per \
         shared-memory segment and connection, ~3 per agent in the world); the limit here is {} (raise it: ulimit -n {need})",
        if raised { r.rlim_max } else { r.rlim_cur }
    ))
}

/// How a binary ended: the one reporting type of every cordon binary.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Exit {
    /// Bad input (scenario, arguments, an existing run directory): exit code 2.
    Input(String),
    /// The run failed (a peer died, a file could not be written): exit code 1.
    Run(String),
    /// Stopped by SIGINT / SIGTERM; the files are complete up to the last tick: 130.
    Interrupted,
}

impl Exit {
    /// Print the one-line message and give the exit code.
    pub fn report(self) -> ExitCode {
        match self {
            Exit::Input(m) => {
                eprintln!("error: {m}");
                ExitCode::from(2)
            }
            Exit::Run(m) => {
                eprintln!("error: {m}");
                ExitCode::from(1)
            }
            Exit::Interrupted => {
                eprintln!("interrupted: the run directory is complete up to the last tick");
                ExitCode::from(130)
            }
        }
    }
}

/// `RUST_LOG`-filtered logging to stderr.
pub fn init_tracing() {
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_default_env())
        .with_writer(std::io::stderr)
        .init();
}

/// Why a process gave up waiting for the world.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PeerError {
    /// The world's process is gone (seen by its pid).
    #[error("the world (pid {0}) is gone")]
    WorldGone(u32),
    /// The world's process lives but sent nothing for this long.
    #[error("no frame from the world for {} s", .0.as_secs())]
    WorldSilent(std::time::Duration),
    /// The bus failed.
    #[error(transparent)]
    Bus(#[from] crate::BusError),
}

/// Waits with `wait(slice_deadline)` in [`crate::Deadlines::liveness`] slices, giving up
/// after `total` or as soon as the world's process (when its pid is known) is gone:
/// every process of a run exits by itself within a slice of a dead world.
/// `Ok(None)`: the world stopped the run ([`crate::BusError::Stopped`]).
pub fn wait_for_world<T>(
    mut wait: impl FnMut(std::time::Instant) -> Result<T, crate::BusError>,
    world_pid: Option<u32>,
    total: std::time::Duration,
) -> Result<Option<T>, PeerError> {
    let slice = crate::Deadlines::default().liveness;
    let end = std::time::Instant::now() + total;
    loop {
        let slice_end = (std::time::Instant::now() + slice).min(end);
        match wait(slice_end) {
            Ok(v) => return Ok(Some(v)),
            Err(crate::BusError::Stopped) => return Ok(None),
            Err(e) if e.is_timeout() => {
                if let Some(pid) = world_pid.filter(|p| !alive(*p)) {
                    return Err(PeerError::WorldGone(pid));
                }
                if std::time::Instant::now() >= end {
                    return Err(PeerError::WorldSilent(total));
                }
            }
            Err(e) => return Err(e.into()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn open_files_within_the_limit_pass_and_beyond_any_limit_say_how_to_raise_it() {
        assert!(raise_open_files(16).is_ok());
        // more than the kernel allows any process (fs.nr_open): the hard limit stays
        let e = raise_open_files(u64::MAX / 2).unwrap_err();
        assert!(e.contains("ulimit -n"), "{e}");
        assert!(open_files_needed(41) > 211, "the world's measured 211 at the paper's size");
        assert!(open_files_needed(4096) <= 20_000, "4,096 agents within a hard limit of 20,000");
    }
}
