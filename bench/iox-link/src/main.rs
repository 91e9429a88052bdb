//! `cordon-iox-link-bench`: the latency of one sample each way between two iceoryx2
//! domains (two processes, each with its own `global.prefix`, so that nothing crosses
//! through shared memory), either through iceoryx2's own Zenoh link (`--via tunnel`:
//! `iceoryx2_link::Link` over `iceoryx2_link_tunnel::Tunnel` over the Zenoh carrier,
//! 0.10, "a prototype" by its README) or through a relay on the `zenoh` crate shaped like
//! cordon-gateway's (`--via relay`: per direction a thread that takes local samples and
//! puts them into the session, and one that re-publishes what the session delivers).
//!
//! `ping` publishes a "frame" of `--down-bytes` on `bench/down` and waits for the "controls"
//! of `--up-bytes` that `pong` publishes on `bench/up` in answer; the round trip is timed
//! `--n` times after `--warmup` unmeasured ones. Both ends and both transports wait for
//! local samples the same way (poll every `--poll-us`), so the transports differ only in
//! what they do between the two iceoryx2 domains. Run by scripts/bench_iox_link.sh.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use clap::{Parser, ValueEnum};
use iceoryx2::config::Config;
use iceoryx2::prelude::*;

/// Most payload bytes a sample carries.
const MAX: usize = 8192;

#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[repr(C)]
#[type_name("cordon_bench::Blob")]
struct Blob {
    seq: u64,
    len: u64,
    bytes: [u8; MAX],
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Role {
    Ping,
    Pong,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Via {
    Tunnel,
    Relay,
}

#[derive(Debug, Parser)]
struct Args {
    #[arg(long, value_enum)]
    role: Role,
    #[arg(long, value_enum)]
    via: Via,
    /// ping: `tcp/127.0.0.1:PORT` to listen on; pong: to connect to.
    #[arg(long)]
    endpoint: String,
    #[arg(long, default_value_t = 2000)]
    n: usize,
    #[arg(long, default_value_t = 200)]
    warmup: usize,
    /// The paper's frame and messages (~4.4 kB).
    #[arg(long, default_value_t = 4400)]
    down_bytes: usize,
    /// The paper's 19 remote controls (~2.1 kB).
    #[arg(long, default_value_t = 2100)]
    up_bytes: usize,
    #[arg(long, default_value_t = 50)]
    poll_us: u64,
    /// Zenoh's adaptive batching off (`transport/link/tx/queue/batching/enabled`).
    #[arg(long)]
    no_batching: bool,
}

type Res<T> = Result<T, String>;

fn iox_config(role: Role) -> Res<Config> {
    let mut c = Config::default();
    let prefix = format!("cordonlink{}{}.", std::process::id(), if role == Role::Ping { "a" } else { "b" });
    c.global.prefix = FileName::new(prefix.as_bytes()).map_err(|e| format!("prefix: {e:?}"))?;
    Ok(c)
}

fn zenoh_config(role: Role, endpoint: &str, no_batching: bool) -> Res<zenoh::Config> {
    let mut z = zenoh::Config::default();
    let set = |z: &mut zenoh::Config, k: &str, v: &str| z.insert_json5(k, v).map_err(|e| format!("zenoh {k}: {e}"));
    set(&mut z, "mode", "\"peer\"")?;
    set(&mut z, "scouting/multicast/enabled", "false")?;
    if no_batching {
        set(&mut z, "transport/link/tx/queue/batching/enabled", "false")?;
    }
    match role {
        Role::Ping => set(&mut z, "listen/endpoints", &format!("[\"{endpoint}\"]"))?,
        Role::Pong => set(&mut z, "connect/endpoints", &format!("[\"{endpoint}\"]"))?,
    }
    Ok(z)
}

fn service(
    node: &Node<ipc::Service>,
    name: &str,
) -> Res<iceoryx2::service::port_factory::publish_subscribe::PortFactory<ipc::Service, Blob, ()>> {
    let n = ServiceName::new(name).map_err(|e| format!("{name}: {e:?}"))?;
    node.service_builder(&n)
        .publish_subscribe::<Blob>()
        .subscriber_max_buffer_size(16)
        .history_size(0)
        .open_or_create()
        .map_err(|e| format!("service {name}: {e:?}"))
}

/// iceoryx2's link in a thread of its own: discover every 100 ms, propagate whenever the
/// carrier wakes it or a poll slice passes (a local sample wakes nothing in 0.10's link).
fn run_tunnel(
    config: Config,
    z: zenoh::Config,
    poll: Duration,
    stop: Arc<AtomicBool>,
) -> Res<std::thread::JoinHandle<Res<()>>> {
    Ok(std::thread::spawn(move || -> Res<()> {
        use iceoryx2_integrations_zenoh_link_carrier::ZenohCarrier;
        use iceoryx2_link::Link;
        use iceoryx2_link_tunnel::Tunnel;
        let node = NodeBuilder::new().config(&config).create::<ipc::Service>().map_err(|e| format!("node: {e:?}"))?;
        let carrier = ZenohCarrier::create(z).map_err(|e| format!("carrier: {e:?}"))?;
        let tunnel = Tunnel::new(carrier, &config);
        let mut link = Link::new(node, tunnel).with_filter(|n| n.as_str().starts_with("bench/"));
        let listener = link.listener().map_err(|e| format!("link listener: {e:?}"))?;
        let mut last = Instant::now() - Duration::from_secs(1);
        while !stop.load(Ordering::Relaxed) {
            if last.elapsed() >= Duration::from_millis(100) {
                link.discover().map_err(|e| format!("discover: {e:?}"))?;
                last = Instant::now();
            }
            link.propagate().map_err(|e| format!("propagate: {e:?}"))?;
            let _ = listener.try_wait(|_| {});
            std::thread::sleep(poll);
        }
        Ok(())
    }))
}

/// A relay like cordon-gateway's: local `out` -> session key `out`, session key `inn` -> local `inn`.
fn run_relay(
    config: Config,
    z: zenoh::Config,
    out: &'static str,
    inn: &'static str,
    poll: Duration,
    stop: Arc<AtomicBool>,
) -> Res<Vec<std::thread::JoinHandle<Res<()>>>> {
    use zenoh::qos::{CongestionControl, Priority};
    use zenoh::Wait;
    let session = zenoh::open(z).wait().map_err(|e| format!("zenoh open: {e}"))?;
    let key = |s: &str| format!("cordonlink/{}", s.replace('/', "_"));
    let mut threads = Vec::new();
    {
        let (config, session, stop, k) = (config.clone(), session.clone(), stop.clone(), key(out));
        threads.push(std::thread::spawn(move || -> Res<()> {
            let node =
                NodeBuilder::new().config(&config).create::<ipc::Service>().map_err(|e| format!("node: {e:?}"))?;
            let sub = service(&node, out)?.subscriber_builder().create().map_err(|e| format!("sub: {e:?}"))?;
            let publisher = session
                .declare_publisher(k)
                .congestion_control(CongestionControl::Block)
                .priority(Priority::RealTime)
                .express(true)
                .wait()
                .map_err(|e| format!("zenoh publisher: {e}"))?;
            while !stop.load(Ordering::Relaxed) {
                match sub.receive().map_err(|e| format!("receive: {e:?}"))? {
                    Some(s) => {
                        let b = s.payload();
                        let mut bytes = Vec::with_capacity(16 + b.len as usize);
                        bytes.extend_from_slice(&b.seq.to_ne_bytes());
                        bytes.extend_from_slice(&b.len.to_ne_bytes());
                        bytes.extend_from_slice(&b.bytes[..b.len as usize]);
                        publisher.put(bytes).wait().map_err(|e| format!("put: {e}"))?;
                    }
                    None => std::thread::sleep(poll),
                }
            }
            Ok(())
        }));
    }
    {
        let (session, stop, k) = (session.clone(), stop.clone(), key(inn));
        threads.push(std::thread::spawn(move || -> Res<()> {
            let node =
                NodeBuilder::new().config(&config).create::<ipc::Service>().map_err(|e| format!("node: {e:?}"))?;
            let publisher = service(&node, inn)?.publisher_builder().create().map_err(|e| format!("pub: {e:?}"))?;
            let sub = session.declare_subscriber(k).wait().map_err(|e| format!("zenoh subscriber: {e}"))?;
            while !stop.load(Ordering::Relaxed) {
                if let Ok(Some(s)) = sub.recv_timeout(Duration::from_millis(20)) {
                    let bytes = s.payload().to_bytes();
                    if bytes.len() < 16 {
                        continue;
                    }
                    let word = |i: usize| u64::from_ne_bytes(bytes[i..i + 8].try_into().unwrap_or([0; 8]));
                    let (seq, len) = (word(0), (word(8) as usize).min(MAX).min(bytes.len() - 16));
                    let mut sample = publisher.loan_uninit().map_err(|e| format!("loan: {e:?}"))?;
                    let mut blob = Blob { seq, len: len as u64, bytes: [0; MAX] };
                    blob.bytes[..len].copy_from_slice(&bytes[16..16 + len]);
                    sample.payload_mut().write(blob);
                    // SAFETY: written just above
                    unsafe { sample.assume_init() }.send().map_err(|e| format!("send: {e:?}"))?;
                }
            }
            Ok(())
        }));
    }
    Ok(threads)
}

fn quantile(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((q * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1]
}

fn main() {
    let a = Args::parse();
    if let Err(e) = run(&a) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn run(a: &Args) -> Res<()> {
    let config = iox_config(a.role)?;
    let z = zenoh_config(a.role, &a.endpoint, a.no_batching)?;
    let poll = Duration::from_micros(a.poll_us);
    let stop = Arc::new(AtomicBool::new(false));
    let node = NodeBuilder::new().config(&config).create::<ipc::Service>().map_err(|e| format!("node: {e:?}"))?;
    let (out, inn, len) = match a.role {
        Role::Ping => ("bench/down", "bench/up", a.down_bytes),
        Role::Pong => ("bench/up", "bench/down", a.up_bytes),
    };
    if len > MAX {
        return Err(format!("at most {MAX} bytes a sample"));
    }
    let publisher = service(&node, out)?.publisher_builder().create().map_err(|e| format!("pub: {e:?}"))?;
    let sub = service(&node, inn)?.subscriber_builder().create().map_err(|e| format!("sub: {e:?}"))?;
    let threads = match a.via {
        Via::Tunnel => vec![run_tunnel(config.clone(), z, poll, stop.clone())?],
        Via::Relay => run_relay(config.clone(), z, out, inn, poll, stop.clone())?,
    };
    let send = |seq: u64| -> Res<()> {
        let mut s = publisher.loan_uninit().map_err(|e| format!("loan: {e:?}"))?;
        s.payload_mut().write(Blob { seq, len: len as u64, bytes: [7; MAX] });
        // SAFETY: written just above
        unsafe { s.assume_init() }.send().map(|_| ()).map_err(|e| format!("send: {e:?}"))
    };
    let wait_for = |seq: u64, until: Instant| -> Res<bool> {
        while Instant::now() < until {
            while let Some(s) = sub.receive().map_err(|e| format!("receive: {e:?}"))? {
                if s.payload().seq == seq {
                    return Ok(true);
                }
            }
            std::thread::sleep(poll);
        }
        Ok(false)
    };
    let total = (a.warmup + a.n) as u64;
    let r = match a.role {
        Role::Ping => {
            // until the far side answers (discovery, connection): seq 0, again and again
            let t0 = Instant::now();
            loop {
                send(0)?;
                if wait_for(0, Instant::now() + Duration::from_millis(200))? {
                    break;
                }
                if t0.elapsed() > Duration::from_secs(60) {
                    return Err("no answer from pong within 60 s".into());
                }
            }
            let connected = t0.elapsed();
            let mut rtt = Vec::with_capacity(a.n);
            for seq in 1..=total {
                let t = Instant::now();
                send(seq)?;
                if !wait_for(seq, t + Duration::from_secs(5))? {
                    return Err(format!("round trip {seq} lost"));
                }
                if seq > a.warmup as u64 {
                    rtt.push(t.elapsed().as_secs_f64() * 1e6);
                }
            }
            send(u64::MAX)?;
            std::thread::sleep(Duration::from_millis(300));
            let (p50, p99) = (quantile(&mut rtt, 0.5), quantile(&mut rtt, 0.99));
            println!(
                "{{\"via\":\"{:?}\",\"n\":{},\"down_bytes\":{},\"up_bytes\":{},\"rtt_p50_us\":{p50:.1},\"rtt_p99_us\":{p99:.1},\"connect_s\":{:.3}}}",
                a.via,
                a.n,
                a.down_bytes,
                a.up_bytes,
                connected.as_secs_f64()
            );
            Ok(())
        }
        Role::Pong => {
            let deadline = Instant::now() + Duration::from_secs(120);
            'outer: while Instant::now() < deadline {
                while let Some(s) = sub.receive().map_err(|e| format!("receive: {e:?}"))? {
                    let seq = s.payload().seq;
                    drop(s);
                    if seq == u64::MAX {
                        break 'outer;
                    }
                    send(seq)?;
                }
                std::thread::sleep(poll);
            }
            Ok(())
        }
    };
    stop.store(true, Ordering::Relaxed);
    for t in threads {
        match t.join() {
            Ok(Ok(())) => {}
            Ok(Err(e)) => return Err(e),
            Err(_) => return Err("a transport thread panicked".into()),
        }
    }
    r
}
