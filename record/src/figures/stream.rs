//! What the figures need of a run, kept tick by tick as the run goes ([`FigureRecorder`],
//! a [`Recorder`]): memory O(N + decimated points), never the whole trajectory.
//!
//! | kept | for | bound |
//! | --- | --- | --- |
//! | the first tick's UGV positions and goals | Fig. 3 | N |
//! | every UGV's trail until the go, sampled every `s` ticks (`s` doubles when full) | Fig. 4 (the snapshot is the sample nearest half-way to the go) | [`TRAIL_POINTS`] in all, 256..8192 per UGV |
//! | the UGVs and phi_g at the go (or at the last tick) | Figs. 6, 7 | N |
//! | min UGV distance and phi_g, min and max per bucket of ticks (the bucket widens when full) | Fig. 5, phi_g | [`SERIES_BUCKETS`] buckets, 2 points each |
//! | UAV paths from the go, the target's track, sampled like the trails | Fig. 7, coverage | [`PATH_POINTS`] per vehicle |
//! | the column switches, the coverage raster (the world's own rule) | Fig. 7, coverage | columns, cells |
//!
//! Decimation is for the eye only: 900 px wide figures cannot show more points than
//! this. Feeding the same ticks gives the same figures, in a run or from run.bin.

use crate::detection::Tracker;
use crate::error::RecordError;
use crate::output::{Recorder, TickView};
use cordon_core::coverage::Coverage;
use cordon_core::metrics::Detection;
use cordon_core::model::Model;
use cordon_core::switching::Phase;
use cordon_core::V2;

/// UGV trail points of Fig. 4, all UGVs together.
pub const TRAIL_POINTS: usize = 4 << 20;
/// Points drawn per UGV trail of Fig. 4 (the samples are thinned to this).
const DRAWN_TRAIL: usize = 400;
/// Points kept per UAV path and for the target's track.
pub const PATH_POINTS: usize = 8192;
/// Buckets of a time series (each keeps its min and its max point).
pub const SERIES_BUCKETS: usize = 2000;

/// Points of a path, m.
pub type Polyline = Vec<(f64, f64)>;

/// A vehicle's state at one tick, in the order the figures draw it.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    pub tick: u64,
    pub t: f64,
    pub phi_g: f64,
    pub ugvs: Vec<V2>,
}

/// Samples every `stride` ticks, the stride doubling when more than `cap` are held.
#[derive(Debug, Clone)]
pub struct Sampler {
    cap: usize,
    stride: u64,
    /// Ticks of the samples (shared by every track of the sampler).
    pub ticks: Vec<u64>,
}

impl Sampler {
    pub fn new(cap: usize) -> Self {
        Sampler { cap: cap.max(2), stride: 1, ticks: Vec::new() }
    }

    /// Whether tick `k` is sampled; when it is, every track pushes one point.
    fn wants(&self, k: u64) -> bool {
        k.is_multiple_of(self.stride)
    }

    /// Drop every other sample when full; then the ticks held before, to thin the
    /// tracks with.
    fn make_room(&mut self) -> Option<Vec<u64>> {
        if self.ticks.len() < self.cap {
            return None;
        }
        let old = self.ticks.clone();
        self.stride *= 2;
        let s = self.stride;
        self.ticks.retain(|t| t.is_multiple_of(s));
        Some(old)
    }

    /// Keep the samples whose tick is a multiple of the new stride.
    fn thin<T: Copy>(&self, track: &mut Vec<T>, old: &[u64]) {
        let s = self.stride;
        let mut j = 0;
        for (i, t) in old.iter().enumerate() {
            if t.is_multiple_of(s) {
                track[j] = track[i];
                j += 1;
            }
        }
        track.truncate(j);
    }
}

/// A time series kept as the min and max point of each bucket of `width` ticks.
#[derive(Debug, Clone)]
pub struct Series {
    width: u64,
    buckets: Vec<Option<[(u64, f64, f64); 2]>>,
    /// Exact extremes of every value pushed.
    pub min: f64,
    pub max: f64,
    /// Smallest positive value pushed.
    pub min_pos: f64,
    last: Option<(u64, f64, f64)>,
}

impl Series {
    pub fn new() -> Self {
        Series {
            width: 1,
            buckets: Vec::new(),
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
            min_pos: f64::INFINITY,
            last: None,
        }
    }

    /// Add value `v` at tick `k`, time `t` (finite values only).
    pub fn push(&mut self, k: u64, t: f64, v: f64) {
        if !v.is_finite() {
            return;
        }
        self.min = self.min.min(v);
        self.max = self.max.max(v);
        if v > 0.0 {
            self.min_pos = self.min_pos.min(v);
        }
        self.last = Some((k, t, v));
        while (k / self.width) as usize >= SERIES_BUCKETS {
            self.width *= 2;
            let old = std::mem::take(&mut self.buckets);
            for pair in old.chunks(2) {
                let merged = pair.iter().flatten().fold(None, |acc: Option<[(u64, f64, f64); 2]>, b| match acc {
                    None => Some(*b),
                    Some([lo, hi]) => {
                        Some([if b[0].2 < lo.2 { b[0] } else { lo }, if b[1].2 > hi.2 { b[1] } else { hi }])
                    }
                });
                self.buckets.push(merged);
            }
        }
        let i = (k / self.width) as usize;
        if self.buckets.len() <= i {
            self.buckets.resize(i + 1, None);
        }
        let p = (k, t, v);
        self.buckets[i] = Some(match self.buckets[i] {
            None => [p, p],
            Some([lo, hi]) => [if v < lo.2 { p } else { lo }, if v > hi.2 { p } else { hi }],
        });
    }

    /// The points to draw, (t, v) in time order: each bucket's min and max, and the last.
    pub fn points(&self) -> Vec<(f64, f64)> {
        let mut out: Vec<(u64, f64, f64)> = Vec::with_capacity(2 * self.buckets.len() + 1);
        for [lo, hi] in self.buckets.iter().flatten() {
            let (a, b) = if lo.0 <= hi.0 { (lo, hi) } else { (hi, lo) };
            out.push(*a);
            if b.0 != a.0 {
                out.push(*b);
            }
        }
        if let Some(l) = self.last {
            if out.last().is_none_or(|p| p.0 != l.0) {
                out.push(l);
            }
        }
        out.into_iter().map(|(_, t, v)| (t, v)).collect()
    }

    /// Points held (bounded by 2 x [`SERIES_BUCKETS`] + 1).
    pub fn len(&self) -> usize {
        2 * self.buckets.iter().flatten().count() + 1
    }

    pub fn is_empty(&self) -> bool {
        self.last.is_none()
    }
}

impl Default for Series {
    fn default() -> Self {
        Self::new()
    }
}

/// Sampled positions of a few vehicles (UAV paths, the target's track).
#[derive(Debug, Clone)]
pub struct Paths {
    sampler: Sampler,
    pub tracks: Vec<Vec<(f64, f64)>>,
    last: Vec<(f64, f64)>,
}

impl Paths {
    fn new(n: usize, cap: usize) -> Self {
        Paths { sampler: Sampler::new(cap), tracks: vec![Vec::new(); n], last: vec![(0.0, 0.0); n] }
    }

    fn push(&mut self, k: u64, pos: impl Iterator<Item = V2>) {
        for (l, p) in self.last.iter_mut().zip(pos) {
            *l = (p.x, p.y);
        }
        if !self.sampler.wants(k) {
            return;
        }
        if let Some(old) = self.sampler.make_room() {
            for t in &mut self.tracks {
                self.sampler.thin(t, &old);
            }
        }
        if self.sampler.wants(k) {
            self.sampler.ticks.push(k);
            for (t, l) in self.tracks.iter_mut().zip(&self.last) {
                t.push(*l);
            }
        }
    }

    /// Track `i` with the latest position appended (the path up to the last tick).
    pub fn path(&self, i: usize) -> Vec<(f64, f64)> {
        let mut p = self.tracks[i].clone();
        if let Some(l) = self.last.get(i) {
            if p.last() != Some(l) {
                p.push(*l);
            }
        }
        p
    }

    /// Points held per track.
    pub fn len(&self) -> usize {
        self.sampler.ticks.len()
    }

    pub fn is_empty(&self) -> bool {
        self.sampler.ticks.is_empty()
    }
}

/// Everything the figures draw, kept as the ticks go by (module docs).
pub struct FigureRecorder {
    footprint: f64,
    /// Fig. 3: the first tick's UGVs and goals.
    pub first: Option<(Vec<V2>, Vec<V2>)>,
    /// Fig. 4: UGV trails until the go (f32: for the eye).
    trail_sampler: Sampler,
    trails: Vec<Vec<[f32; 2]>>,
    trails_open: bool,
    /// The go's first tick (Sweep or Done), UGVs and phi_g there.
    pub go: Option<Snapshot>,
    /// The last tick seen, with UGVs while there is no go.
    pub last: Option<Snapshot>,
    pub min_sep: Series,
    pub phi_g: Series,
    /// UAV paths from the go on.
    pub uav_paths: Paths,
    pub track: Paths,
    /// Column switches: (mean UAV position, k, t).
    pub switches: Vec<(V2, u32, f64)>,
    prev_phase: Option<Phase>,
    pub coverage: Coverage,
    tracker: Option<Tracker>,
    given: Option<Option<Detection>>,
    /// Set when the ticks come from a cut run.bin.
    pub truncated: bool,
    ticks: u64,
}

impl FigureRecorder {
    /// A recorder for a run of `model`. `recompute_detection`: find the target's first
    /// detection from the track (a run.bin without its end record); a run gives the
    /// world's own with [`Self::set_detection`].
    pub fn new(model: &Model, recompute_detection: bool) -> Self {
        let n = model.n_ugv().max(1);
        let per_ugv = (TRAIL_POINTS / n).clamp(256, 8192);
        FigureRecorder {
            footprint: model.scenario.uav.footprint_width,
            first: None,
            trail_sampler: Sampler::new(per_ugv),
            trails: vec![Vec::new(); model.n_ugv()],
            trails_open: true,
            go: None,
            last: None,
            min_sep: Series::new(),
            phi_g: Series::new(),
            uav_paths: Paths::new(model.n_uav(), PATH_POINTS),
            track: Paths::new(1, PATH_POINTS),
            switches: Vec::new(),
            prev_phase: None,
            coverage: Coverage::new(&model.partition.columns),
            tracker: recompute_detection.then(|| Tracker::new(model)),
            given: None,
            truncated: false,
            ticks: 0,
        }
    }

    /// The world's detection (the end record's, or `world.metrics.detection`).
    pub fn set_detection(&mut self, d: Option<Detection>) {
        self.given = Some(d);
    }

    /// The target's first detection: the world's if given, else the one recomputed.
    pub fn detection(&self) -> Option<Detection> {
        match &self.given {
            Some(d) => d.clone(),
            None => self.tracker.as_ref().and_then(|t| t.found().cloned()),
        }
    }

    /// Ticks fed.
    pub fn ticks(&self) -> u64 {
        self.ticks
    }

    /// Fig. 4's snapshot: the trail sample nearest half-way (in ticks) to the go, or to
    /// the last tick; (its tick, every UGV's trail up to it).
    pub fn converging(&self) -> Option<(u64, Vec<Polyline>)> {
        let end = self.go.as_ref().or(self.last.as_ref())?.tick;
        let half = end / 2;
        let ticks = &self.trail_sampler.ticks;
        let n = ticks.partition_point(|&t| t <= half);
        let upto = match (n.checked_sub(1), ticks.get(n)) {
            (Some(a), Some(&b)) if b - half < half - ticks[a] && b <= end => n + 1,
            (None, Some(_)) => 1,
            _ => n,
        };
        let tick = *ticks.get(upto.checked_sub(1)?)?;
        // drawn with at most ~DRAWN_TRAIL points each, the snapshot last
        let m = upto.div_ceil(DRAWN_TRAIL).max(1);
        let trails = self
            .trails
            .iter()
            .map(|t| {
                let t = &t[..upto.min(t.len())];
                let mut v: Vec<(f64, f64)> = t.iter().step_by(m).map(|p| (p[0] as f64, p[1] as f64)).collect();
                if let Some(p) = t.last().filter(|_| (t.len() - 1) % m != 0) {
                    v.push((p[0] as f64, p[1] as f64));
                }
                v
            })
            .collect();
        Some((tick, trails))
    }

    /// Points held, all stores together (the memory bound the tests check).
    pub fn points_held(&self) -> usize {
        self.trails.iter().map(Vec::len).sum::<usize>()
            + self.min_sep.len()
            + self.phi_g.len()
            + self.uav_paths.len() * self.uav_paths.tracks.len()
            + self.track.len()
    }
}

impl Recorder for FigureRecorder {
    fn record(&mut self, v: &TickView) -> Result<(), RecordError> {
        let f = v.frame;
        let g = v.globals;
        let k = f.tick;
        self.ticks += 1;
        if self.first.is_none() {
            self.first = Some((f.ugvs.iter().map(|u| u.pos).collect(), v.goals.points.clone()));
        }
        let at_go = self.go.is_none() && g.phase.past_go();
        let snap = |s: &mut Option<Snapshot>, with_ugvs: bool| {
            let s = s.get_or_insert_with(|| Snapshot { tick: k, t: f.t, phi_g: g.phi_g, ugvs: Vec::new() });
            s.tick = k;
            s.t = f.t;
            s.phi_g = g.phi_g;
            if with_ugvs {
                s.ugvs.clear();
                s.ugvs.extend(f.ugvs.iter().map(|u| u.pos));
            }
        };
        if at_go {
            snap(&mut self.go, true);
            self.trails_open = false;
            self.last = self.last.take().map(|mut l| {
                l.ugvs = Vec::new();
                l
            });
        }
        snap(&mut self.last, self.go.is_none());
        // Fig. 4 trails (until the go; the sample at the go itself closes them).
        if self.trails_open && self.trail_sampler.wants(k) {
            if let Some(old) = self.trail_sampler.make_room() {
                for t in &mut self.trails {
                    self.trail_sampler.thin(t, &old);
                }
            }
            if self.trail_sampler.wants(k) {
                self.trail_sampler.ticks.push(k);
                for (t, u) in self.trails.iter_mut().zip(&f.ugvs) {
                    t.push([u.pos.x as f32, u.pos.y as f32]);
                }
            }
        }
        self.min_sep.push(k, f.t, v.min_sep_m);
        self.phi_g.push(k, f.t, g.phi_g);
        if self.go.is_some() {
            self.uav_paths.push(k, f.uavs.iter().map(|u| u.pos));
        }
        self.track.push(k, std::iter::once(v.target));
        if let Some(Phase::Sweep(c)) = self.prev_phase {
            if g.phase != Phase::Sweep(c) {
                let mean = cordon_core::switching::mean(f.uavs.iter().filter(|u| u.alive).map(|u| u.pos));
                self.switches.push((mean, c, f.t));
            }
        }
        self.prev_phase = Some(g.phase);
        if matches!(g.phase, Phase::Sweep(_)) {
            for u in &f.uavs {
                self.coverage.mark(u.pos, self.footprint);
            }
        }
        if let Some(t) = &mut self.tracker {
            t.push(f, g, v.target);
        }
        Ok(())
    }
}

impl FigureRecorder {
    /// No more ticks (closes the recomputed detection, [`Tracker::finish`]).
    pub fn end_of_ticks(&mut self) {
        if let Some(t) = &mut self.tracker {
            t.finish();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_series_keeps_spikes_and_stays_bounded() {
        let mut s = Series::new();
        for k in 0..1_000_000u64 {
            let v = if k == 777_777 {
                -5.0
            } else if k == 123_456 {
                99.0
            } else {
                (k % 10) as f64
            };
            s.push(k, k as f64, v);
        }
        assert!(s.len() <= 2 * SERIES_BUCKETS + 1, "{}", s.len());
        let p = s.points();
        assert!(p.len() <= 2 * SERIES_BUCKETS + 1);
        assert!(p.contains(&(777_777.0, -5.0)) && p.contains(&(123_456.0, 99.0)));
        assert!(p.windows(2).all(|w| w[0].0 < w[1].0));
        assert_eq!(p.last(), Some(&(999_999.0, 9.0)));
        assert_eq!((s.min, s.max, s.min_pos), (-5.0, 99.0, 1.0));
    }

    #[test]
    fn the_recorder_holds_a_bounded_number_of_points_on_a_long_run() {
        use cordon_core::frame::{Frame, Globals, Goals, Vehicle};
        let toml = "[area]\ncolumns = 4\ncolumn_width = 375.0\nheight = 1500.0\n[ugv]\ncount = 39\n[uav]\ncount = 3\n";
        let s = cordon_core::scenario::parse(toml, "p.toml", "p", &[]).unwrap();
        let model = Model::new(&s).unwrap();
        let mut r = FigureRecorder::new(&model, true);
        let veh = |x: f64| Vehicle { pos: V2::new(x, 0.0), vel: V2::zeros(), alive: true };
        let goals = Goals { generation: 0, points: vec![V2::zeros(); 39] };
        let mut frame =
            Frame { tick: 0, t: 0.0, phase: Phase::Converge, ugvs: vec![veh(0.0); 39], uavs: vec![veh(0.0); 3] };
        let mut held = Vec::new();
        for k in 0..400_000u64 {
            let phase = if k < 100_000 { Phase::Converge } else { Phase::Sweep(1) };
            frame.tick = k;
            frame.t = k as f64 * 0.05;
            frame.phase = phase;
            for (i, v) in frame.ugvs.iter_mut().chain(frame.uavs.iter_mut()).enumerate() {
                v.pos = V2::new((k % 1000) as f64 + i as f64, (k / 1000) as f64);
            }
            let g = Globals {
                tick: k,
                gamma: 0.0,
                log_beta: 0.0,
                phi_g: 1.0 / (1.0 + k as f64),
                gamma_a: 0.0,
                log_beta_a: 0.0,
                phase,
                goal_generation: 0,
            };
            let view = TickView {
                frame: &frame,
                globals: &g,
                goals: &goals,
                min_sep_m: 100.0 + (k % 7) as f64,
                target: V2::new(1e9, 1e9),
            };
            r.record(&view).unwrap();
            if k % 50_000 == 49_999 {
                held.push(r.points_held());
            }
        }
        let cap = 39 * 8192 + 2 * (2 * SERIES_BUCKETS + 1) + 4 * PATH_POINTS;
        assert!(held.iter().all(|&h| h <= cap), "{held:?} > {cap}");
        // past the caps the count no longer grows with ticks
        let late = &held[held.len() - 4..];
        assert!(late.iter().max().unwrap() - late.iter().min().unwrap() <= late[0] / 2 + 1, "{held:?}");
        assert!(r.min_sep.len() <= 2 * SERIES_BUCKETS + 1);
        assert!(r.uav_paths.len() <= PATH_POINTS && r.track.len() <= PATH_POINTS);
        assert_eq!(r.ticks(), 400_000);
        assert!(r.go.as_ref().is_some_and(|g| g.tick == 100_000));
    }

    #[test]
    fn paths_stay_bounded_and_end_at_the_last_point() {
        let mut p = Paths::new(2, 100);
        for k in 0..100_000u64 {
            p.push(k, [V2::new(k as f64, 0.0), V2::new(0.0, k as f64)].into_iter());
        }
        assert!(p.len() <= 100 && p.len() >= 50, "{}", p.len());
        let a = p.path(0);
        assert_eq!(a.first(), Some(&(0.0, 0.0)));
        assert_eq!(a.last(), Some(&(99_999.0, 0.0)));
        assert!(a.windows(2).all(|w| w[0].0 < w[1].0));
        assert_eq!(p.tracks[0].len(), p.tracks[1].len());
    }
}
