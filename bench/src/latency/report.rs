//! Quantiles, the hop breakdown computed from the children's records, and the
//! CSV / markdown output.

use std::fmt::Write as _;
use std::path::Path;

use super::child::{AGENT_REC, COORD_REC, MAGIC, UNSET, WORLD_HDR, WORLD_REC};
use super::{HostInfo, LatencyReport, LatencyRow, PingPong};

/// Quantiles of a sample, in microseconds (nearest rank: `p` is the smallest
/// value with at least `p` of the samples at or below it).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Quantiles {
    /// Number of samples (0: no data, every field 0).
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Smallest sample.
    pub min: f64,
    /// Median.
    pub p50: f64,
    /// 95th percentile.
    pub p95: f64,
    /// 99th percentile.
    pub p99: f64,
    /// 99.9th percentile.
    pub p999: f64,
    /// Largest sample.
    pub max: f64,
}

impl Quantiles {
    /// Quantiles of nanosecond samples (sorted in place).
    pub fn from_ns(samples: &mut [u64]) -> Self {
        if samples.is_empty() {
            return Quantiles::default();
        }
        samples.sort_unstable();
        let n = samples.len();
        let q = |p: f64| samples[((p * n as f64).ceil() as usize).clamp(1, n) - 1] as f64 / 1e3;
        Quantiles {
            n,
            mean: samples.iter().map(|&s| s as f64).sum::<f64>() / n as f64 / 1e3,
            min: samples[0] as f64 / 1e3,
            p50: q(0.50),
            p95: q(0.95),
            p99: q(0.99),
            p999: q(0.999),
            max: samples[n - 1] as f64 / 1e3,
        }
    }

    /// True if there are samples and `min <= p50 <= p95 <= p99 <= p999 <= max`.
    pub fn is_ordered(&self) -> bool {
        self.n > 0
            && self.min <= self.p50
            && self.p50 <= self.p95
            && self.p95 <= self.p99
            && self.p99 <= self.p999
            && self.p999 <= self.max
    }
}

/// Where the time of a tick goes. Every hop is a per-tick value (one sample per
/// measured tick) unless noted; all timestamps are CLOCK_MONOTONIC, taken in the
/// process where the event happened. `w0` is the world's clock just before
/// `publish_frame(t)`, `w2` just after `collect(t)` returned.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Hops {
    /// World: the `publish_frame` call itself (loan, copy N vehicles, send,
    /// wake-up: one futex syscall, or one datagram per listener with events).
    pub publish: Quantiles,
    /// World: CPU time of its thread inside `publish_frame` (`publish` minus the
    /// time the world was preempted, e.g. by the agents it just woke on its core).
    pub publish_cpu: Quantiles,
    /// World: CPU time of its thread inside `collect` (draining, spinning).
    pub collect_cpu: Quantiles,
    /// Frame published (`w0`) -> the *first* agent's `wait_frame` returned.
    pub wake_first: Quantiles,
    /// `w0` -> the median agent's `wait_frame` returned (median over the agents
    /// that answered the tick).
    pub wake_median: Quantiles,
    /// `w0` -> the *last* agent's `wait_frame` returned. On 2 cores most of it is
    /// queueing behind the other agents, not wake-up latency.
    pub wake_last: Quantiles,
    /// `w0` -> the last agent starts publishing its control. The tick is exactly
    /// `agents_done + ctl_to_world`.
    pub agents_done: Quantiles,
    /// Last control published (the latest agent timestamp just before
    /// `publish_control`) -> the world's `collect` returned: the agent's send and
    /// wake-up, the world's wake-up and drain of the controls.
    pub ctl_to_world: Quantiles,
    /// Central mode: `w0` -> the coordinator's `wait_frame` returned.
    pub coord_seen: Quantiles,
    /// Central mode: `w0` -> the coordinator starts publishing globals(t).
    pub coord_pub: Quantiles,
    /// Central mode, per agent and tick: how long an agent waited for the
    /// globals after it had its frame (0 if they were already there).
    pub globals_wait: Quantiles,
    /// Per agent and tick: the agent's own work, taking its vehicle out of the
    /// frame + the dummy math (excludes every wait and the publish; the port copies
    /// and checks the frame inside `wait_frame`, which the wake-up hops hold).
    pub compute: Quantiles,
    /// Per agent and tick: the `publish_control` call (send + wake-up).
    pub ctl_publish: Quantiles,
}

/// Tick latency and hops of one row, from the children's record files.
pub(crate) struct Parsed {
    pub ready_ns: u64,
    pub steal_pct: Option<f64>,
    pub busy_pct: Option<f64>,
    pub tick: Quantiles,
    pub hops: Hops,
    pub missing: u64,
    pub wrong: u64,
    pub globals_missing: u64,
    pub measured: u64,
}

fn median(v: &mut [u64]) -> u64 {
    v.sort_unstable();
    v[(v.len() - 1) / 2]
}

/// Builds the row's numbers. `agents[id]` is agent `id`'s record file
/// (`None`: it wrote none), `coord` the coordinator's (central mode).
pub(crate) fn parse(world: &[u64], agents: &[Option<Vec<u64>>], coord: Option<&[u64]>) -> Result<Parsed, String> {
    if world.len() < WORLD_HDR || world[0] != MAGIC {
        return Err("the world's record file is broken".into());
    }
    let n_rec = world[7] as usize;
    let recs = &world[WORLD_HDR..];
    if recs.len() != n_rec * WORLD_REC {
        return Err("the world's record file is truncated".into());
    }
    let (steal, total, idle) = (world[4], world[5], world[6]);
    let pct = |x: u64| (total > 0).then(|| 100.0 * x as f64 / total as f64);
    let mut tick = Vec::with_capacity(n_rec);
    let mut publish = Vec::with_capacity(n_rec);
    let (mut publish_cpu, mut collect_cpu) = (Vec::with_capacity(n_rec), Vec::with_capacity(n_rec));
    let (mut wake_first, mut wake_median, mut wake_last) = (Vec::new(), Vec::new(), Vec::new());
    let (mut agents_done, mut ctl_to_world) = (Vec::new(), Vec::new());
    let (mut coord_seen, mut coord_pub) = (Vec::new(), Vec::new());
    let (mut globals_wait, mut compute, mut ctl_publish) = (Vec::new(), Vec::new(), Vec::new());
    let (mut missing, mut wrong, mut globals_missing) = (0, 0, 0);
    let mut seen = Vec::with_capacity(agents.len());
    for (k, r) in recs.chunks_exact(WORLD_REC).enumerate() {
        let (t, w0, w1, w2) = (r[0], r[1], r[2], r[3]);
        if t == UNSET {
            continue;
        }
        missing += r[4];
        wrong += r[5];
        globals_missing += r[6];
        tick.push(w2 - w0);
        publish.push(w1 - w0);
        publish_cpu.push(r[7]);
        collect_cpu.push(r[8]);
        seen.clear();
        let mut last_pub = None::<u64>;
        for a in agents.iter().flatten() {
            let Some(a) = a.get(k * AGENT_REC..(k + 1) * AGENT_REC) else { continue };
            // [tick, seen, copied, globals, pub, sent]; causality makes every
            // difference below non-negative, saturate anyway.
            if a[0] != t {
                continue;
            }
            seen.push(a[1].saturating_sub(w0));
            last_pub = last_pub.max(Some(a[4]));
            globals_wait.push(a[3].saturating_sub(a[2]));
            compute.push(a[2].saturating_sub(a[1]) + a[4].saturating_sub(a[3]));
            ctl_publish.push(a[5].saturating_sub(a[4]));
        }
        if let Some(lp) = last_pub {
            wake_first.push(*seen.iter().min().unwrap_or(&0));
            wake_last.push(*seen.iter().max().unwrap_or(&0));
            wake_median.push(median(&mut seen));
            agents_done.push(lp.saturating_sub(w0));
            ctl_to_world.push(w2.saturating_sub(lp));
        }
        if let Some(c) = coord.and_then(|c| c.get(k * COORD_REC..(k + 1) * COORD_REC)) {
            if c[0] == t {
                coord_seen.push(c[1].saturating_sub(w0));
                coord_pub.push(c[2].saturating_sub(w0));
            }
        }
    }
    let central = coord.is_some();
    let q = |v: &mut Vec<u64>| Quantiles::from_ns(v);
    Ok(Parsed {
        ready_ns: world[1],
        steal_pct: pct(steal),
        busy_pct: pct(total.saturating_sub(idle)),
        measured: tick.len() as u64,
        tick: q(&mut tick),
        hops: Hops {
            publish: q(&mut publish),
            publish_cpu: q(&mut publish_cpu),
            collect_cpu: q(&mut collect_cpu),
            wake_first: q(&mut wake_first),
            wake_median: q(&mut wake_median),
            wake_last: q(&mut wake_last),
            agents_done: q(&mut agents_done),
            ctl_to_world: q(&mut ctl_to_world),
            coord_seen: q(&mut coord_seen),
            coord_pub: q(&mut coord_pub),
            globals_wait: if central { q(&mut globals_wait) } else { Quantiles::default() },
            compute: q(&mut compute),
            ctl_publish: q(&mut ctl_publish),
        },
        missing,
        wrong,
        globals_missing,
    })
}

// ---------------------------------------------------------------- output

/// The CSV header of [`LatencyReport::to_csv`].
pub const CSV_HEADER: &str = "agents,strategy,central,processes,cores,cpu_model,ticks,warmup,measured,startup_s,\
steal_pct,cpu_busy_pct,other_cpu_pct,missing,wrong,globals_missing,\
tick_p50_us,tick_p95_us,tick_p99_us,tick_p999_us,tick_max_us,tick_mean_us,\
publish_p50_us,publish_p99_us,publish_cpu_p50_us,publish_cpu_p99_us,collect_cpu_p50_us,collect_cpu_p99_us,wake_first_p50_us,wake_first_p99_us,wake_median_p50_us,wake_median_p99_us,\
wake_last_p50_us,wake_last_p99_us,agents_done_p50_us,agents_done_p99_us,ctl_to_world_p50_us,ctl_to_world_p99_us,\
coord_seen_p50_us,coord_seen_p99_us,coord_pub_p50_us,coord_pub_p99_us,globals_wait_p50_us,globals_wait_p99_us,\
compute_p50_us,compute_p99_us,ctl_publish_p50_us,ctl_publish_p99_us,inproc_tick_p50_us,inproc_tick_p99_us,\
math_ns,math_iters,event_pp_same_p50_us,event_pp_cross_p50_us,futex_pp_same_p50_us,futex_pp_cross_p50_us,error";

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| format!("{x:.1}"))
}

fn pp(pingpong: &[PingPong], kind: &str, same: bool) -> Option<f64> {
    pingpong.iter().find(|p| p.kind == kind && p.same_core == same).map(|p| p.rtt.p50)
}

fn csv_text(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_owned()
    }
}

impl LatencyReport {
    /// One CSV line per row (agents x strategy), with [`CSV_HEADER`]; times in µs.
    pub fn to_csv(&self) -> String {
        let mut out = String::from(CSV_HEADER);
        out.push('\n');
        let pp = |kind, same| opt(pp(&self.pingpong, kind, same));
        for r in &self.rows {
            let h = &r.hops;
            let f1 = |x: f64| format!("{x:.1}");
            let c = |x: f64| if r.central { f1(x) } else { String::new() };
            let mut v: Vec<String> = vec![
                r.agents.to_string(),
                r.strategy.to_string(),
                u8::from(r.central).to_string(),
                r.processes.to_string(),
                self.host.cores.to_string(),
                csv_text(&self.host.cpu_model),
                r.ticks.to_string(),
                r.warmup.to_string(),
                r.measured.to_string(),
                format!("{:.2}", r.startup_s),
                opt(r.steal_pct),
                opt(r.cpu_busy_pct),
                opt(r.other_cpu_pct),
                r.missing.to_string(),
                r.wrong.to_string(),
                r.globals_missing.to_string(),
            ];
            let t = &r.tick;
            v.extend([t.p50, t.p95, t.p99, t.p999, t.max, t.mean].map(f1));
            for q in [&h.publish, &h.publish_cpu, &h.collect_cpu, &h.wake_first, &h.wake_median, &h.wake_last] {
                v.extend([f1(q.p50), f1(q.p99)]);
            }
            for q in [&h.agents_done, &h.ctl_to_world] {
                v.extend([f1(q.p50), f1(q.p99)]);
            }
            for q in [&h.coord_seen, &h.coord_pub, &h.globals_wait] {
                v.extend([c(q.p50), c(q.p99)]);
            }
            let f2 = |x: f64| format!("{x:.2}");
            v.extend([f2(h.compute.p50), f2(h.compute.p99), f2(h.ctl_publish.p50), f2(h.ctl_publish.p99)]);
            v.extend([f1(r.inproc.p50), f1(r.inproc.p99)]);
            v.extend([self.math_ns.to_string(), self.math_iters.to_string()]);
            v.extend([pp("event", true), pp("event", false), pp("futex", true), pp("futex", false)]);
            v.push(csv_text(r.error.as_deref().unwrap_or("")));
            out.push_str(&v.join(","));
            out.push('\n');
        }
        out
    }

    /// Writes [`LatencyReport::to_csv`] to `path`.
    pub fn write_csv(&self, path: &Path) -> std::io::Result<()> {
        std::fs::write(path, self.to_csv())
    }

    /// Markdown: a title line with cores and CPU, the latency table, the hop
    /// table, the ping-pong floor and the definitions.
    pub fn markdown(&self) -> String {
        let HostInfo { cores, cpu_model, kernel } = &self.host;
        let mut s = String::new();
        let central = self.rows.iter().any(|r| r.central);
        let _ = writeln!(
            s,
            "Lockstep tick latency, multi-process: 1 world + N agent processes{}; {cores} cores (nproc), \
             CPU: {cpu_model}, Linux {kernel}; ~{} ns of dummy math per agent ({} iterations).\n",
            if central { " + 1 coordinator (central mode)" } else { "" },
            self.math_ns,
            self.math_iters,
        );
        s.push_str(
            "| N | strategy | ticks | tick p50 | p95 | p99 | p99.9 | max | in-process N x math p50 | startup s \
             | steal % | other load % | missing |\n|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
        );
        for r in &self.rows {
            if let Some(e) = &r.error {
                let _ = writeln!(s, "| {} | {} | FAILED: {} ||||||||||", r.agents, r.strategy, e.replace('|', "/"));
                continue;
            }
            let _ = writeln!(
                s,
                "| {} | {} | {} | {:.0} | {:.0} | {:.0} | {:.0} | {:.0} | {:.1} | {:.1} | {} | {} | {} |",
                r.agents,
                r.strategy,
                r.measured,
                r.tick.p50,
                r.tick.p95,
                r.tick.p99,
                r.tick.p999,
                r.tick.max,
                r.inproc.p50,
                r.startup_s,
                opt(r.steal_pct),
                opt(r.other_cpu_pct),
                r.missing + r.globals_missing,
            );
        }
        s.push_str(
            "\nHops, p50 over ticks (µs; p99 in parentheses; [world CPU time p50]):\n\n\
             | N | strategy | publish (world CPU) | frame -> first agent | -> median agent | -> last agent | coord: frame -> globals pub \
             | agent globals wait | agent compute | ctl publish | last ctl -> world | agents done |\n\
             |---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
        );
        for r in self.rows.iter().filter(|r| r.error.is_none()) {
            let h = &r.hops;
            let f = |q: &Quantiles| format!("{:.1} ({:.0})", q.p50, q.p99);
            let c = |q: &Quantiles| if r.central { f(q) } else { "-".into() };
            let _ = writeln!(
                s,
                "| {} | {} | {} [{:.1}] | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                r.agents,
                r.strategy,
                f(&h.publish),
                h.publish_cpu.p50,
                f(&h.wake_first),
                f(&h.wake_median),
                f(&h.wake_last),
                c(&h.coord_pub),
                c(&h.globals_wait),
                f(&h.compute),
                f(&h.ctl_publish),
                f(&h.ctl_to_world),
                f(&h.agents_done),
            );
        }
        if !self.pingpong.is_empty() {
            s.push_str("\nFloor, ping-pong round trip between two processes (µs):\n\n| wake-up | cores | p50 | p99 |\n|---|---|---:|---:|\n");
            for p in &self.pingpong {
                let _ = writeln!(
                    s,
                    "| {} | {} | {:.1} | {:.1} |",
                    if p.kind == "event" { "iceoryx2 event" } else { "raw futex" },
                    if p.same_core { "same core" } else { "cross core" },
                    p.rtt.p50,
                    p.rtt.p99
                );
            }
        }
        s.push_str(
            "\nDefinitions (CLOCK_MONOTONIC in each process; w0 = world just before publish_frame): tick = w0 -> \
             collect returned with every control (and the globals). publish = the world's publish_frame call, wall \
             time (it includes being preempted by the agents it woke on its own core), [world CPU] = its thread CPU \
             time in that call. frame -> first/median/last agent = w0 -> that \
             agent's wait_frame returned (min/median/max over agents, per tick). agent compute = taking its vehicle out of the frame + math (the port copies \
             and checks the frame inside wait_frame, so that is in the wake-up hops). \
             last ctl -> world = latest agent's publish_control start -> collect returned. agents done = w0 -> that \
             same instant, so tick = agents done + last ctl -> world. in-process = the same math for N agents in one \
             loop, no bus. steal % = /proc/stat steal over the measured ticks; other load % = CPU time of every \
             other process during the row (a concurrent build or test: compare such rows with care).\n",
        );
        s
    }
}

impl LatencyRow {
    /// No error, every tick measured, controls complete and correct, quantiles
    /// ordered, nothing of the run left behind.
    pub fn ok(&self) -> bool {
        self.error.is_none()
            && self.missing == 0
            && self.wrong == 0
            && self.globals_missing == 0
            && self.measured == self.ticks
            && self.leftovers == 0
            && self.tick.is_ordered()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_quantiles() {
        let mut v: Vec<u64> = (1..=1000).map(|x| x * 1000).collect();
        let q = Quantiles::from_ns(&mut v);
        assert_eq!((q.p50, q.p95, q.p99, q.p999, q.max), (500.0, 950.0, 990.0, 999.0, 1000.0));
        assert!(q.is_ordered());
        assert!(!Quantiles::from_ns(&mut []).is_ordered());
        assert_eq!(Quantiles::from_ns(&mut [7000]).p999, 7.0);
    }

    #[test]
    fn csv_rows_match_the_header() {
        let row = LatencyRow {
            agents: 3,
            strategy: cordon_bus::WakeStrategy::Futex,
            central: true,
            processes: 5,
            ticks: 1,
            warmup: 0,
            measured: 1,
            startup_s: 0.1,
            steal_pct: None,
            cpu_busy_pct: Some(50.0),
            other_cpu_pct: Some(0.0),
            tick: Quantiles::default(),
            hops: Hops::default(),
            inproc: Quantiles::default(),
            missing: 0,
            wrong: 0,
            globals_missing: 0,
            leftovers: 0,
            error: Some("a, \"b\"".into()),
        };
        let rep = LatencyReport {
            host: HostInfo { cores: 2, cpu_model: "X, Y".into(), kernel: "k".into() },
            math_ns: 1000,
            math_iters: 300,
            rows: vec![row],
            pingpong: Vec::new(),
        };
        let csv = rep.to_csv();
        let mut lines = csv.lines();
        let cols = |l: &str| l.replace("\"X, Y\"", "x").replace("\"a, \"\"b\"\"\"", "e").split(',').count();
        let header = lines.next().unwrap();
        assert_eq!(header, CSV_HEADER);
        assert_eq!(cols(lines.next().unwrap()), cols(header), "{csv}");
        assert!(rep.markdown().contains("2 cores (nproc), CPU: X, Y"));
    }
}
