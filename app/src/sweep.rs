//! Many seeds of one scenario in process, on every core (`cordon sweep`): per-seed rows
//! and an aggregate.

use crate::error::RunError;
use crate::inproc;
use cordon_core::model::Model;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// One seed's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub seed: u64,
    pub detected: bool,
    pub by: String,
    pub detection_time_s: f64,
    pub go_time_s: f64,
    pub go_lower_bound_s: f64,
    pub sweep_end_s: f64,
    pub columns_swept: u32,
    pub min_coverage: f64,
    pub min_sep_m: f64,
    pub shell_breaches: u64,
    pub assignment_total_m: f64,
    pub ugv_distance_m: f64,
    pub uav_distance_m: f64,
    pub ticks: u64,
    /// Neighbour messages each live agent perceived per tick (0 without messages).
    pub msgs_heard: f64,
    /// p50 and p99 of the UGVs' relative phi_g estimate error (NaN: no estimates).
    pub phi_error_p50: f64,
    pub phi_error_p99: f64,
    /// Samples of the coordinator's that reached an agent after the assignment.
    pub coordinator_samples: u64,
}

/// Most seeds one command takes (a sweep keeps one row per seed).
pub const MAX_SEEDS: u64 = 1_000_000;

/// `--seeds`: `A..B` (inclusive) or a single seed; at most [`MAX_SEEDS`] of them (also
/// `cordon bench mission`'s).
pub fn parse_seeds(s: &str) -> Result<std::ops::RangeInclusive<u64>, String> {
    let bad = || format!("--seeds {s:?}: expected A..B with A <= B, or one seed");
    let (a, b) = s.split_once("..").unwrap_or((s, s));
    let a: u64 = a.trim().parse().map_err(|_| bad())?;
    let b: u64 = b.trim().parse().map_err(|_| bad())?;
    if a > b {
        return Err(bad());
    }
    if b - a >= MAX_SEEDS {
        return Err(format!("--seeds {s:?}: {} seeds: allowed at most {MAX_SEEDS}", (b - a).saturating_add(1)));
    }
    Ok(a..=b)
}

pub const CSV_HEADER: &str = "seed,detected,by,detection_time_s,go_time_s,go_lower_bound_s,go_ratio,sweep_end_s,columns_swept,min_coverage,min_sep_m,shell_breaches,assignment_total_m,ugv_distance_m,uav_distance_m,ticks,msgs_heard,phi_error_p50,phi_error_p99,coordinator_samples";

/// Fields of a seeds.csv row.
const FIELDS: usize = 20;

impl Row {
    pub fn csv(&self) -> String {
        format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            self.seed,
            self.detected,
            self.by,
            self.detection_time_s,
            self.go_time_s,
            self.go_lower_bound_s,
            self.go_time_s / self.go_lower_bound_s,
            self.sweep_end_s,
            self.columns_swept,
            self.min_coverage,
            self.min_sep_m,
            self.shell_breaches,
            self.assignment_total_m,
            self.ugv_distance_m,
            self.uav_distance_m,
            self.ticks,
            self.msgs_heard,
            self.phi_error_p50,
            self.phi_error_p99,
            self.coordinator_samples
        )
    }
}

/// seeds.csv: the header, then one row per seed in the order given.
pub fn seeds_csv(rows: &[Row]) -> String {
    let mut csv = String::from(CSV_HEADER);
    csv.push('\n');
    for r in rows {
        csv.push_str(&r.csv());
        csv.push('\n');
    }
    csv
}

impl Row {
    /// A row of seeds.csv read back. Exact: `f64`'s `Display` is the shortest text that
    /// parses to the same bits (NaN and inf included), and the line must be the one
    /// [`Row::csv`] writes of the row read (so `go_ratio`, which is derived, agrees too).
    pub fn parse(line: &str) -> Result<Row, String> {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != FIELDS {
            return Err(format!("{} fields, expected {FIELDS} ({CSV_HEADER})", f.len()));
        }
        fn num<T: std::str::FromStr>(f: &[&str], i: usize) -> Result<T, String> {
            let name = CSV_HEADER.split(',').nth(i).unwrap_or("?");
            f[i].parse().map_err(|_| format!("{name} {:?}: not a number", f[i]))
        }
        let detected = match f[1] {
            "true" => true,
            "false" => false,
            x => return Err(format!("detected {x:?}: expected true or false")),
        };
        let row = Row {
            seed: num(&f, 0)?,
            detected,
            by: f[2].to_string(),
            detection_time_s: num(&f, 3)?,
            go_time_s: num(&f, 4)?,
            go_lower_bound_s: num(&f, 5)?,
            sweep_end_s: num(&f, 7)?,
            columns_swept: num(&f, 8)?,
            min_coverage: num(&f, 9)?,
            min_sep_m: num(&f, 10)?,
            shell_breaches: num(&f, 11)?,
            assignment_total_m: num(&f, 12)?,
            ugv_distance_m: num(&f, 13)?,
            uav_distance_m: num(&f, 14)?,
            ticks: num(&f, 15)?,
            msgs_heard: num(&f, 16)?,
            phi_error_p50: num(&f, 17)?,
            phi_error_p99: num(&f, 18)?,
            coordinator_samples: num(&f, 19)?,
        };
        if row.csv() != line {
            return Err("not as `cordon sweep` writes it (edited?)".into());
        }
        Ok(row)
    }
}

/// Fly one seed (the model's scenario with `run.seed` replaced).
pub fn one(model: &Model, seed: u64) -> Result<Row, RunError> {
    let mut s = model.scenario.clone();
    s.run.seed = seed;
    let m = Model::new(&s)?;
    let w = inproc::run(&m, &mut [], |_| true)?;
    let x = &w.metrics;
    let d = x.detection.as_ref();
    Ok(Row {
        seed,
        detected: d.is_some(),
        by: d.map_or(String::new(), |d| d.agent.kind.name().to_string()),
        detection_time_s: d.map_or(f64::NAN, |d| d.time_s),
        go_time_s: x.go_time_s.unwrap_or(f64::NAN),
        go_lower_bound_s: x.go_time_lower_bound_s.unwrap_or(f64::NAN),
        sweep_end_s: x.sweep_end_time_s.unwrap_or(f64::NAN),
        columns_swept: x.columns_swept(),
        min_coverage: x.coverage.iter().copied().fold(f64::INFINITY, f64::min),
        min_sep_m: x.min_ugv_separation_m,
        shell_breaches: x.shell_breaches,
        assignment_total_m: x.assignment_total_m.unwrap_or(f64::NAN),
        ugv_distance_m: x.ugv_distance_m,
        uav_distance_m: x.uav_distance_m,
        ticks: w.tick(),
        msgs_heard: if x.exchange.agent_ticks == 0 {
            0.0
        } else {
            x.exchange.heard as f64 / x.exchange.agent_ticks as f64
        },
        phi_error_p50: x.exchange.phi_error.quantile(0.5).unwrap_or(f64::NAN),
        phi_error_p99: x.exchange.phi_error.quantile(0.99).unwrap_or(f64::NAN),
        coordinator_samples: x.exchange.central.iter().map(|&c| u64::from(c)).sum(),
    })
}

/// Every seed of `seeds`, `jobs` threads; rows in seed order. `progress` is called
/// after each finished seed with the number done.
pub fn run(
    model: &Model,
    seeds: &[u64],
    jobs: usize,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<Vec<Row>, SweepError> {
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let out: Mutex<Vec<Option<Result<Row, RunError>>>> = Mutex::new(vec![None; seeds.len()]);
    std::thread::scope(|sc| {
        for _ in 0..jobs.max(1) {
            sc.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                if i >= seeds.len() {
                    break;
                }
                let r = one(model, seeds[i]);
                if let Ok(mut o) = out.lock() {
                    o[i] = Some(r);
                }
                progress(done.fetch_add(1, Ordering::Relaxed) + 1);
            });
        }
    });
    let out = out.into_inner().map_err(|_| SweepError::Worker)?;
    out.into_iter()
        .zip(seeds)
        .map(|(r, &seed)| match r {
            Some(r) => r.map_err(|source| SweepError::Seed { seed, source }),
            None => Err(SweepError::Worker),
        })
        .collect()
}

/// Why a sweep failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SweepError {
    #[error("seed {seed}: {source}")]
    Seed { seed: u64, source: RunError },
    #[error("a sweep worker panicked")]
    Worker,
}

/// Quantile q of finite values (linear interpolation); NaN when there are none.
pub fn quantile(values: &[f64], q: f64) -> f64 {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let pos = q * (v.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    v[lo] + (v[hi] - v[lo]) * (pos - lo as f64)
}

/// The aggregate of a sweep.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Aggregate {
    pub seeds: usize,
    /// Fraction of seeds whose UGVs reached the go (phi_g < threshold).
    pub go_rate: f64,
    pub detection_rate: f64,
    pub detected_by_ugv: usize,
    pub detected_by_uav: usize,
    pub detection_time_s: [f64; 3],
    pub go_time_s: [f64; 3],
    pub go_ratio: [f64; 3],
    pub min_sep_m: f64,
    pub shell_breaches: u64,
    pub assignment_total_m_mean: f64,
    pub ugv_distance_m_mean: f64,
    pub uav_distance_m_mean: f64,
    /// The smallest column coverage of any seed, and its p50 over seeds.
    pub min_coverage: f64,
    pub min_coverage_p50: f64,
    /// Messages each live agent perceived per tick, mean over seeds.
    pub msgs_heard_mean: f64,
    /// p50 over seeds of each seed's p50 and p99 phi_g estimate error (NaN: none).
    pub phi_error_p50: f64,
    pub phi_error_p99: f64,
    /// Samples of the coordinator's that reached an agent after the assignment, summed.
    pub coordinator_samples: u64,
}

pub fn aggregate(rows: &[Row]) -> Aggregate {
    let n = rows.len().max(1) as f64;
    let q3 = |f: &dyn Fn(&Row) -> f64| {
        let v: Vec<f64> = rows.iter().map(f).collect();
        [quantile(&v, 0.1), quantile(&v, 0.5), quantile(&v, 0.9)]
    };
    let mean = |f: &dyn Fn(&Row) -> f64| rows.iter().map(f).sum::<f64>() / n;
    Aggregate {
        seeds: rows.len(),
        go_rate: rows.iter().filter(|r| r.go_time_s.is_finite()).count() as f64 / n,
        detection_rate: rows.iter().filter(|r| r.detected).count() as f64 / n,
        detected_by_ugv: rows.iter().filter(|r| r.by == "ugv").count(),
        detected_by_uav: rows.iter().filter(|r| r.by == "uav").count(),
        detection_time_s: q3(&|r| r.detection_time_s),
        go_time_s: q3(&|r| r.go_time_s),
        go_ratio: q3(&|r| r.go_time_s / r.go_lower_bound_s),
        min_sep_m: rows.iter().map(|r| r.min_sep_m).fold(f64::INFINITY, f64::min),
        shell_breaches: rows.iter().map(|r| r.shell_breaches).sum(),
        assignment_total_m_mean: mean(&|r| r.assignment_total_m),
        ugv_distance_m_mean: mean(&|r| r.ugv_distance_m),
        uav_distance_m_mean: mean(&|r| r.uav_distance_m),
        min_coverage: rows.iter().map(|r| r.min_coverage).fold(f64::INFINITY, f64::min),
        min_coverage_p50: q3(&|r| r.min_coverage)[1],
        msgs_heard_mean: mean(&|r| r.msgs_heard),
        phi_error_p50: q3(&|r| r.phi_error_p50)[1],
        phi_error_p99: q3(&|r| r.phi_error_p99)[1],
        coordinator_samples: rows.iter().map(|r| r.coordinator_samples).sum(),
    }
}

/// What a sweep writes, from its rows in seed order: the one function behind both
/// `cordon sweep` and `cordon sweep merge`, so a merged sweep is the same bytes.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// seeds.csv.
    pub csv: String,
    /// aggregate.json.
    pub json: String,
    /// The markdown table (header and one row, each line ending in a newline).
    pub table: String,
}

/// The [`Report`] of `rows` (seed order), labelled `label` in the table.
pub fn report(label: &str, rows: &[Row]) -> Result<Report, serde_json::Error> {
    let agg = aggregate(rows);
    let (head, row) = markdown(label, &agg);
    Ok(Report { csv: seeds_csv(rows), json: serde_json::to_string_pretty(&agg)?, table: format!("{head}\n{row}\n") })
}

/// The aggregate as a markdown table (one row).
pub fn markdown(label: &str, a: &Aggregate) -> (String, String) {
    let head = "| run | seeds | go reached | detected | by ugv/uav | detection s p10/p50/p90 | go s p50 | go / bound p50 (p90) | min sep m | breaches | assignment m | UGV m | UAV m | coverage min (p50) | msgs heard / agent / tick | phi_g error p50 / p99 | coordinator samples |\n| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |".to_string();
    let phi = if a.phi_error_p50.is_finite() {
        format!("{:.3} / {:.2}", a.phi_error_p50, a.phi_error_p99)
    } else {
        "–".to_string()
    };
    let row = format!(
        "| {label} | {} | {:.0} % | {:.0} % | {}/{} | {:.0}/{:.0}/{:.0} | {:.1} | {:.3} ({:.3}) | {:.1} | {} | {:.0} | {:.0} | {:.0} | {:.4} ({:.4}) | {:.1} | {phi} | {} |",
        a.seeds,
        a.go_rate * 100.0,
        a.detection_rate * 100.0,
        a.detected_by_ugv,
        a.detected_by_uav,
        a.detection_time_s[0],
        a.detection_time_s[1],
        a.detection_time_s[2],
        a.go_time_s[1],
        a.go_ratio[1],
        a.go_ratio[2],
        a.min_sep_m,
        a.shell_breaches,
        a.assignment_total_m_mean,
        a.ugv_distance_m_mean,
        a.uav_distance_m_mean,
        a.min_coverage,
        a.min_coverage_p50,
        a.msgs_heard_mean,
        a.coordinator_samples
    );
    (head, row)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(seed: u64) -> Row {
        let even = seed.is_multiple_of(2);
        Row {
            seed,
            detected: even,
            by: if even { "uav".into() } else { String::new() },
            detection_time_s: if even { 0.1 + 0.2 } else { f64::NAN },
            go_time_s: 369.20000000000005,
            go_lower_bound_s: -0.0,
            sweep_end_s: f64::INFINITY,
            columns_swept: 4,
            min_coverage: f64::MIN_POSITIVE / 3.0,
            min_sep_m: 1e300,
            shell_breaches: u64::MAX,
            assignment_total_m: f64::NEG_INFINITY,
            ugv_distance_m: 1.0 / 3.0,
            uav_distance_m: 0.0,
            ticks: 11271,
            msgs_heard: 36.5,
            phi_error_p50: f64::NAN,
            phi_error_p99: 1e-3,
            coordinator_samples: 7,
        }
    }

    #[test]
    fn rows_read_back_bit_for_bit() {
        for seed in [1, 2] {
            let r = row(seed);
            let back = Row::parse(&r.csv()).expect("parse");
            let bits = |r: &Row| {
                [r.detection_time_s, r.go_time_s, r.go_lower_bound_s, r.sweep_end_s, r.min_coverage, r.min_sep_m]
                    .map(f64::to_bits)
            };
            assert_eq!(r.csv(), back.csv());
            assert_eq!(bits(&r)[1..], bits(&back)[1..], "seed {seed}");
            assert_eq!(r.detection_time_s.is_nan(), back.detection_time_s.is_nan());
        }
        let rows = [row(1), row(2)];
        let back: Vec<Row> = seeds_csv(&rows).lines().skip(1).map(|l| Row::parse(l).expect("parse")).collect();
        assert_eq!(report("x", &rows).expect("report"), report("x", &back).expect("report"));
    }

    #[test]
    fn edited_or_short_rows_are_refused() {
        let line = row(2).csv();
        assert!(Row::parse(&line.replacen("2,true", "2,yes", 1)).is_err());
        assert!(Row::parse(&line.replacen(",uav,", ",uav,x,", 1)).is_err());
        // go_ratio is derived: a line whose ratio does not follow is not one cordon wrote
        let mut f: Vec<&str> = line.split(',').collect();
        f[6] = "2";
        assert!(Row::parse(&f.join(",")).unwrap_err().contains("edited"));
        assert!(Row::parse("").is_err());
    }
}
