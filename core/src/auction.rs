//! Decentralised guard-point assignment (`ugv.assignment = "auction"`): a synchronous
//! (Jacobi) Bertsekas auction with eps-scaling whose whole state every participant
//! replicates.
//!
//! # The protocol
//!
//! Every participant holds the same [`AuctionState`] (eps, prices, who holds what) and
//! the same cost matrix (built from frame 0 with
//! [`crate::assignment::distance_matrix`]). In round `r` every bidder that holds nothing
//! computes its [`bid`] from the prices after round `r - 1`; every participant then
//! reads *all* bids of round `r` and applies [`resolve_round`]: per object the highest
//! amount wins (ties: the lower bidder id), the price becomes the winning amount, the
//! previous holder of a won object holds nothing again. Both are deterministic
//! functions of bits every participant has, so every replica is bit-identical after
//! every round, and [`run`] — which calls exactly these two functions for all bidders
//! in one process — yields the very same assignment as the multi-process auction.
//!
//! # Bidders, objects, spares
//!
//! Costs are `cost[point][vehicle]` (rows are guard points, as in
//! [`crate::assignment`]); the benefit of a pair is `-cost` (we minimise the total
//! Euclidean distance). The UGVs bid (bidder `b` is UGV `b`, hosted by agent `b`; its
//! cost row is column `b` of `cost`: a UGV needs nothing but its own position and the
//! public prices), the objects are the guard points. With spares (`n_ugv > n_points`)
//! the problem is made square with `n_ugv - n_points` dummy points whose cost is the
//! same for every UGV ([`Problem::dummy_cost`], the largest real cost): that adds a
//! constant to every complete assignment, so the optimum is unchanged, and the UGVs
//! holding a dummy are the spares (they keep their initial position as goal). Why
//! dummies and not the textbook alternative, guard points bidding for UGVs (bidding
//! from the smaller side ends, and with zero initial prices is `n eps`-optimal): that
//! bound needs every UGV nobody holds to have the lowest price, which eps-scaling
//! breaks (a UGV priced up in an early phase and free at the end keeps its stale
//! price — measured: 5-54 km above the optimum), and without eps-scaling the Jacobi
//! auction needs 1000-4000 rounds on the paper layout. Identical dummies start a price
//! war (every bid on a dummy raises its price by about eps); eps-scaling keeps it short
//! and [`bid`] breaks ties between equally good objects starting at the bidder's own
//! index, so that in one round the spares spread over the dummies instead of all
//! bidding for the first one.
//!
//! # eps-scaling and the bound
//!
//! eps starts at `C / 32` (`C`: the range of the costs) and is divided by 4 after each
//! phase down to [`EPS_M`] = 1 m; a phase ends when every bidder holds an object, the
//! next starts with the same prices and every bidder free. Every bid keeps
//! eps-complementary slackness for its bidder (it takes an object within eps of its
//! best value at the new prices) and prices only rise, so at the end of the last phase
//! the total is within `n_ugv * EPS_M` of the optimum ([`Problem::bound`]; paper layout:
//! 38 m on totals of 80-97 km). Measured on the paper layout, seeds 1-20: ~180 rounds
//! (at most 360) instead of ~1600 (at most 2400) without scaling.
//!
//! # Termination
//!
//! Prices never fall. While a bidder holds nothing, some object was not bid for in
//! this phase, and no bid makes an object dearer than that one plus `C + eps`; so in a
//! phase each price rises by at most `2 C + 2 eps0`, by at least eps per winning bid,
//! and each round has a bid: [`Problem::max_rounds`] bounds the rounds (enforced). A bid
//! that does not exceed the price (eps below the precision of the prices) is an error,
//! never a silent stall.

use crate::assignment::{self, AssignError, Assignment};

/// Final bid increment eps, metres (bound: `n_ugv` metres).
pub const EPS_M: f64 = 1.0;
/// eps of the first phase: the range of the costs divided by this.
pub const START_DIVISOR: f64 = 32.0;
/// eps is divided by this after each phase.
pub const SCALING_FACTOR: f64 = 4.0;

/// The eps of each phase: `start`, `start / factor`, ... down to `end`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Schedule {
    /// eps of the first phase, metres.
    pub start: f64,
    /// eps is divided by this after each phase (> 1).
    pub factor: f64,
    /// eps of the last phase, metres (the bound is `n * end`).
    pub end: f64,
}

impl Schedule {
    /// One phase at `eps`: no scaling.
    pub fn fixed(eps: f64) -> Self {
        Schedule { start: eps, factor: 2.0, end: eps }
    }

    /// The eps after `eps`, None after the last phase.
    pub fn next(&self, eps: f64) -> Option<f64> {
        (eps > self.end).then(|| (eps / self.factor).max(self.end))
    }

    fn check(&self) -> Result<(), AssignError> {
        let ok = |x: f64| x > 0.0 && x.is_finite();
        if ok(self.end) && ok(self.start) && self.start >= self.end && self.factor > 1.0 && self.factor.is_finite() {
            Ok(())
        } else {
            Err(AssignError::Auction(RoundError::BadSchedule { schedule: *self }))
        }
    }
}

/// One auction problem: `n_ugv` bidders (UGVs) for `n_ugv` objects (the guard points,
/// then the dummy points).
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// `costs[ugv][object]`, metres.
    costs: Vec<Vec<f64>>,
    schedule: Schedule,
    n_points: usize,
    dummy_cost: f64,
}

impl Problem {
    /// The auction for `cost[point][vehicle]` (rows: guard points), eps-scaled from
    /// `C / START_DIVISOR` down to `eps` (metres). Same checks as
    /// [`assignment::hungarian`].
    pub fn new(cost: &[Vec<f64>], eps: f64) -> Result<Self, AssignError> {
        let (lo, hi) = range(cost);
        let start = if hi > lo { ((hi - lo) / START_DIVISOR).max(eps) } else { eps };
        Self::with_schedule(cost, Schedule { start, factor: SCALING_FACTOR, end: eps })
    }

    /// As [`Problem::new`] with an explicit eps schedule.
    pub fn with_schedule(cost: &[Vec<f64>], schedule: Schedule) -> Result<Self, AssignError> {
        let (n_points, n_ugv) = assignment::check(cost)?;
        schedule.check()?;
        let dummy_cost = range(cost).1.max(0.0);
        let costs = (0..n_ugv)
            .map(|v| (0..n_ugv).map(|o| if o < n_points { cost[o][v] } else { dummy_cost }).collect())
            .collect();
        Ok(Problem { costs, schedule, n_points, dummy_cost })
    }

    /// The eps schedule.
    pub fn schedule(&self) -> Schedule {
        self.schedule
    }

    /// Number of bidders = number of objects = `n_ugv`.
    pub fn n(&self) -> usize {
        self.costs.len()
    }

    /// Number of guard points (objects `0..n_points`; the rest are dummies).
    pub fn n_points(&self) -> usize {
        self.n_points
    }

    /// Cost of a dummy point for every UGV: the largest real cost (metres).
    pub fn dummy_cost(&self) -> f64 {
        self.dummy_cost
    }

    /// The cost row of UGV `bidder` (its cost for each object).
    pub fn row(&self, bidder: usize) -> &[f64] {
        &self.costs[bidder]
    }

    /// Prices 0, nobody holds anything, round 0, eps of the first phase.
    pub fn initial_state(&self) -> AuctionState {
        AuctionState::new(self.n(), self.schedule)
    }

    /// The final total is within this of the optimum: `n_ugv * eps_end`, metres.
    pub fn bound(&self) -> f64 {
        self.n() as f64 * self.schedule.end
    }

    /// Upper bound on the number of rounds (module docs, "Termination").
    pub fn max_rounds(&self) -> u32 {
        let (lo, hi) = (0.0f64.min(range(&self.costs).0), range(&self.costs).1);
        let rise = 2.0 * (hi - lo) + 2.0 * self.schedule.start;
        let (mut eps, mut total) = (self.schedule.start, 0.0);
        loop {
            total += self.n() as f64 * ((rise / eps).ceil() + 1.0);
            match self.schedule.next(eps) {
                Some(e) => eps = e,
                None => break,
            }
        }
        total.min(u32::MAX as f64) as u32
    }

    /// `vehicle_of_point` of a finished auction (None before the end).
    pub fn vehicle_of_point(&self, s: &AuctionState) -> Option<Vec<usize>> {
        if !s.is_done() || s.owner.len() != self.n() {
            return None;
        }
        s.owner[..self.n_points].iter().copied().collect()
    }
}

/// (min, max) of every cost; (inf, -inf) without any.
fn range(cost: &[Vec<f64>]) -> (f64, f64) {
    cost.iter().flatten().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| (lo.min(x), hi.max(x)))
}

/// A bid of round `r`: `bidder` offers to pay `amount` for `object`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bid {
    pub bidder: usize,
    pub object: usize,
    /// The new price offered (> the object's current price).
    pub amount: f64,
}

/// The replicated state after a round.
#[derive(Debug, Clone, PartialEq)]
pub struct AuctionState {
    /// Rounds resolved so far (all phases).
    pub round: u32,
    /// eps-scaling phase, 0-based.
    pub phase: u32,
    /// eps of the current phase.
    pub eps: f64,
    /// The eps schedule (fixed).
    pub schedule: Schedule,
    /// Price of each object.
    pub prices: Vec<f64>,
    /// The bidder holding each object.
    pub owner: Vec<Option<usize>>,
    /// The object each bidder holds.
    pub held: Vec<Option<usize>>,
    /// Bids resolved so far (the auction's bid messages; "no bid"s excluded).
    pub bids: u64,
}

impl AuctionState {
    /// Round 0: prices 0, nobody holds anything, eps = `schedule.start` (no phase at
    /// all without bidders).
    pub fn new(n: usize, schedule: Schedule) -> Self {
        AuctionState {
            round: 0,
            phase: 0,
            eps: if n == 0 { schedule.end } else { schedule.start },
            schedule,
            prices: vec![0.0; n],
            owner: vec![None; n],
            held: vec![None; n],
            bids: 0,
        }
    }

    /// The last phase is over: every bidder holds an object at the final eps.
    pub fn is_done(&self) -> bool {
        self.schedule.next(self.eps).is_none() && self.held.iter().all(Option::is_some)
    }

    /// Bidder `b` bids in the next round (it holds nothing).
    pub fn is_bidding(&self, b: usize) -> bool {
        matches!(self.held.get(b), Some(None))
    }

    /// The bidders of the next round, ascending.
    pub fn bidders(&self) -> impl Iterator<Item = usize> + '_ {
        self.held.iter().enumerate().filter(|(_, h)| h.is_none()).map(|(b, _)| b)
    }

    /// FNV-1a over round, phase, eps, bids, every price's bits and every holder: equal
    /// digests mean equal replicas (exchanged with every message to detect a replica
    /// that diverged).
    pub fn digest(&self) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut eat = |x: u64| {
            for b in x.to_le_bytes() {
                h ^= u64::from(b);
                h = h.wrapping_mul(0x0000_0100_0000_01b3);
            }
        };
        eat(u64::from(self.round) << 32 | u64::from(self.phase));
        eat(self.eps.to_bits());
        eat(self.bids);
        for p in &self.prices {
            eat(p.to_bits());
        }
        for o in &self.owner {
            eat(o.map_or(u64::MAX, |b| b as u64));
        }
        h
    }
}

/// Why a round (or the auction) was rejected.
#[derive(Debug, Clone, PartialEq)]
pub enum RoundError {
    /// eps values not positive and finite, or a factor <= 1.
    BadSchedule { schedule: Schedule },
    /// A bid from a bidder that does not exist or already holds an object.
    UnexpectedBid { round: u32, bidder: usize },
    /// Two bids from one bidder in one round.
    DuplicateBid { round: u32, bidder: usize },
    /// A bidder that holds nothing did not bid.
    MissingBid { round: u32, bidder: usize },
    /// A bid for an object that does not exist.
    BadObject { round: u32, bidder: usize, object: usize },
    /// The amount is not finite or does not exceed the object's price (eps below the
    /// precision of the prices).
    LowBid { round: u32, bidder: usize, object: usize, amount: f64, price: f64 },
    /// More rounds than [`Problem::max_rounds`].
    TooManyRounds { rounds: u32 },
    /// The outcome of a state that is not finished was asked for.
    Unfinished { rounds: u32 },
}

impl std::fmt::Display for RoundError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RoundError::BadSchedule { schedule: s } => write!(
                f,
                "auction eps schedule {} / {} down to {}: needs eps > 0 and a factor > 1",
                s.start, s.factor, s.end
            ),
            RoundError::UnexpectedBid { round, bidder } => {
                write!(f, "auction round {round}: bid from bidder {bidder}, which does not bid")
            }
            RoundError::DuplicateBid { round, bidder } => {
                write!(f, "auction round {round}: two bids from bidder {bidder}")
            }
            RoundError::MissingBid { round, bidder } => {
                write!(f, "auction round {round}: no bid from bidder {bidder}, which holds nothing")
            }
            RoundError::BadObject { round, bidder, object } => {
                write!(f, "auction round {round}: bidder {bidder} bid for object {object}, which does not exist")
            }
            RoundError::LowBid { round, bidder, object, amount, price } => write!(
                f,
                "auction round {round}: bidder {bidder} offered {amount} for object {object} at price {price}"
            ),
            RoundError::TooManyRounds { rounds } => write!(f, "auction did not end within {rounds} rounds"),
            RoundError::Unfinished { rounds } => write!(f, "auction not finished after {rounds} rounds"),
        }
    }
}

impl std::error::Error for RoundError {}

/// The bid of `bidder` whose costs are `costs_row` at `prices` (the prices after the
/// previous round): the object `j*` of best value `v_j = -cost_j - price_j`, offered at
/// `price_j* + (v_j* - v_second) + eps` — the price at which `j*` is exactly as good as
/// the second best, plus eps (a single object: its price plus eps). Ties between
/// equally good objects go to the first one in the order `bidder, bidder + 1, ...`
/// (cyclic), which spreads equal bidders over equal objects (the dummies). None when
/// there is nothing to bid for (no objects, or row and prices of different lengths).
pub fn bid(bidder: usize, costs_row: &[f64], prices: &[f64], eps: f64) -> Option<Bid> {
    let n = costs_row.len();
    if n == 0 || n != prices.len() {
        return None;
    }
    let first = bidder % n;
    let (mut best, mut best_v) = (first, -costs_row[first] - prices[first]);
    let mut second = f64::NEG_INFINITY;
    for k in 1..n {
        let j = (first + k) % n;
        let v = -costs_row[j] - prices[j];
        if v > best_v {
            (second, best, best_v) = (best_v, j, v);
        } else if v > second {
            second = v;
        }
    }
    if n == 1 {
        second = best_v;
    }
    Some(Bid { bidder, object: best, amount: prices[best] + (best_v - second) + eps })
}

/// Round `state.round + 1`: every bidder that holds nothing in `state` must bid exactly
/// once (the order of `bids` does not matter). Per object the highest amount wins, ties
/// to the lower bidder id; the winner holds the object at that price and its previous
/// holder holds nothing. When every bidder then holds an object and the phase was not
/// the last, the next phase starts: eps shrinks by the schedule's factor, prices stay,
/// every bidder is free. Invalid or incomplete bids are an error (a replica that
/// diverged, or a broken peer), never a guess.
pub fn resolve_round(state: &AuctionState, bids: &[Bid]) -> Result<AuctionState, RoundError> {
    let round = state.round.saturating_add(1);
    let n_objects = state.prices.len();
    let mut seen = vec![false; state.held.len()];
    let mut best: Vec<Option<(f64, usize)>> = vec![None; n_objects];
    for b in bids {
        if !state.is_bidding(b.bidder) {
            return Err(RoundError::UnexpectedBid { round, bidder: b.bidder });
        }
        if std::mem::replace(&mut seen[b.bidder], true) {
            return Err(RoundError::DuplicateBid { round, bidder: b.bidder });
        }
        let Some(&price) = state.prices.get(b.object) else {
            return Err(RoundError::BadObject { round, bidder: b.bidder, object: b.object });
        };
        if !b.amount.is_finite() || !(b.amount > price) {
            return Err(RoundError::LowBid { round, bidder: b.bidder, object: b.object, amount: b.amount, price });
        }
        let slot = &mut best[b.object];
        let wins = match *slot {
            None => true,
            Some((a, who)) => b.amount > a || (b.amount == a && b.bidder < who),
        };
        if wins {
            *slot = Some((b.amount, b.bidder));
        }
    }
    if let Some(bidder) = state.bidders().find(|&b| !seen[b]) {
        return Err(RoundError::MissingBid { round, bidder });
    }
    let mut next = state.clone();
    next.round = round;
    next.bids += bids.len() as u64;
    for (object, w) in best.into_iter().enumerate() {
        if let Some((amount, winner)) = w {
            if let Some(prev) = next.owner[object] {
                next.held[prev] = None;
            }
            next.owner[object] = Some(winner);
            next.held[winner] = Some(object);
            next.prices[object] = amount;
        }
    }
    if next.held.iter().all(Option::is_some) {
        if let Some(eps) = next.schedule.next(next.eps) {
            next.eps = eps;
            next.phase += 1;
            next.held.iter_mut().for_each(|h| *h = None);
            next.owner.iter_mut().for_each(|o| *o = None);
        }
    }
    Ok(next)
}

/// A finished auction.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    pub assignment: Assignment,
    /// Rounds of all phases.
    pub rounds: u32,
    /// eps-scaling phases.
    pub phases: u32,
    /// Bids over all rounds (a multi-process run also sends one "no bid" per round
    /// from every agent that holds an object).
    pub bids: u64,
    /// The total is within this of the optimum, metres.
    pub bound: f64,
    /// Digest of the final state (equal in every replica).
    pub digest: u64,
}

/// Every round of `p` in this process, calling exactly [`bid`] (for every bidder that
/// holds nothing) and [`resolve_round`], like the agents of a multi-process run.
pub fn run(p: &Problem) -> Result<Outcome, AssignError> {
    let mut s = p.initial_state();
    let max = p.max_rounds();
    while !s.is_done() {
        if s.round >= max {
            return Err(AssignError::Auction(RoundError::TooManyRounds { rounds: s.round }));
        }
        let bids: Vec<Bid> = s.bidders().filter_map(|b| bid(b, p.row(b), &s.prices, s.eps)).collect();
        s = resolve_round(&s, &bids).map_err(AssignError::Auction)?;
    }
    finish(p, &s)
}

/// The outcome of the finished state `s` of `p` (what every replica computes at the end).
pub fn finish(p: &Problem, s: &AuctionState) -> Result<Outcome, AssignError> {
    let of_point = p.vehicle_of_point(s).ok_or(AssignError::Auction(RoundError::Unfinished { rounds: s.round }))?;
    let cost: Vec<Vec<f64>> = (0..p.n_points).map(|q| p.costs.iter().map(|row| row[q]).collect()).collect();
    Ok(Outcome {
        assignment: assignment::evaluate(&cost, of_point)?,
        rounds: s.round,
        phases: s.phase + 1,
        bids: s.bids,
        bound: p.bound(),
        digest: s.digest(),
    })
}

/// The auction of `cost[point][vehicle]` with eps-scaling down to [`EPS_M`], in this
/// process: within `n_ugv * EPS_M` metres of [`assignment::hungarian`].
pub fn auction(cost: &[Vec<f64>]) -> Result<Assignment, AssignError> {
    Ok(run(&Problem::new(cost, EPS_M)?)?.assignment)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::assignment::{distance_matrix, hungarian};
    use crate::geometry::V2;
    use crate::rng::{Rng, Stream};

    fn random(rng: &mut Rng, rows: usize, cols: usize) -> Vec<Vec<f64>> {
        let pts: Vec<V2> = (0..rows).map(|_| V2::new(rng.range(-1e3, 1e3), rng.range(-1e3, 1e3))).collect();
        let veh: Vec<V2> = (0..cols).map(|_| V2::new(rng.range(-5e3, 5e3), rng.range(-5e3, 5e3))).collect();
        distance_matrix(&pts, &veh)
    }

    fn assert_valid(a: &Assignment, rows: usize, cols: usize) {
        assert_eq!(a.vehicle_of_point.len(), rows);
        let mut seen = vec![false; cols];
        for &v in &a.vehicle_of_point {
            assert!(v < cols && !std::mem::replace(&mut seen[v], true), "{:?}", a.vehicle_of_point);
        }
    }

    /// (auction - hungarian) total, checked against the bound; the outcome.
    fn within_bound(c: &[Vec<f64>], p: &Problem) -> (f64, Outcome) {
        let h = hungarian(c).unwrap();
        let o = run(p).unwrap();
        assert_valid(&o.assignment, c.len(), c[0].len());
        let gap = o.assignment.total - h.total;
        assert!(gap >= -1e-6 * h.total.max(1.0), "auction beat the optimum by {}", -gap);
        assert!(gap <= o.bound, "{} vs {} (bound {})", o.assignment.total, h.total, o.bound);
        assert!(o.bids >= c.len() as u64 && u64::from(o.rounds) <= o.bids);
        (gap, o)
    }

    #[test]
    fn auction_within_n_eps_of_hungarian_square_and_rectangular() {
        let mut rng = Rng::new(21, Stream::Target, 0);
        let (mut rounds, mut bids, mut worst) = (0u64, 0u64, 0.0f64);
        let sizes = [(1, 0), (2, 0), (5, 0), (5, 3), (12, 0), (12, 1), (20, 20), (38, 0), (38, 5), (60, 0), (60, 4)];
        for &(n, extra) in &sizes {
            for _ in 0..4 {
                let c = random(&mut rng, n, n + extra);
                let p = Problem::new(&c, EPS_M).unwrap();
                assert_eq!(p.bound(), (n + extra) as f64);
                let (gap, o) = within_bound(&c, &p);
                worst = worst.max(gap / o.bound);
                rounds += u64::from(o.rounds);
                bids += o.bids;
            }
        }
        println!("random instances: {rounds} rounds, {bids} bids in all; worst gap {worst:.3} of the n*eps bound");
    }

    #[test]
    fn unscaled_and_small_eps_are_within_their_bounds() {
        let mut rng = Rng::new(22, Stream::Target, 0);
        for extra in [0, 3] {
            let c = random(&mut rng, 30, 30 + extra);
            let (_, o) = within_bound(&c, &Problem::new(&c, 0.01).unwrap());
            assert!((o.bound - (30 + extra) as f64 * 0.01).abs() < 1e-12);
            let (_, o) = within_bound(&c, &Problem::with_schedule(&c, Schedule::fixed(EPS_M)).unwrap());
            assert_eq!(o.phases, 1);
        }
    }

    #[test]
    fn deterministic_and_equal_to_a_replicated_run() {
        let mut rng = Rng::new(23, Stream::Target, 0);
        for extra in [0, 2] {
            let c = random(&mut rng, 25, 25 + extra);
            let p = Problem::new(&c, EPS_M).unwrap();
            let a = run(&p).unwrap();
            assert_eq!(a, run(&p).unwrap());
            assert!(a.phases > 1);
            // Three replicas, each computing only "its" bidders' bids, exchanging them in
            // a scrambled order: identical states after every round.
            let mut replicas = vec![p.initial_state(); 3];
            while !replicas[0].is_done() {
                let mut bids: Vec<Bid> = Vec::new();
                for (k, s) in replicas.iter().enumerate() {
                    let mine = s.bidders().filter(|b| b % 3 == k);
                    bids.extend(mine.filter_map(|b| bid(b, p.row(b), &s.prices, s.eps)));
                }
                bids.reverse();
                for (k, s) in replicas.iter_mut().enumerate() {
                    let len = bids.len().max(1);
                    bids.rotate_left(k % len);
                    *s = resolve_round(s, &bids).unwrap();
                }
                assert!(replicas.iter().all(|s| s.digest() == replicas[0].digest() && *s == replicas[0]));
            }
            assert_eq!(finish(&p, &replicas[0]).unwrap(), a);
        }
    }

    #[test]
    fn ties_and_degenerate_instances_terminate() {
        // every vehicle at the same distance from every point
        for (rows, cols) in [(1, 1), (1, 3), (4, 4), (4, 7), (10, 10), (3, 30)] {
            let c = vec![vec![5.0; cols]; rows];
            let o = run(&Problem::new(&c, EPS_M).unwrap()).unwrap();
            assert_valid(&o.assignment, rows, cols);
            assert_eq!(o.assignment.total, 5.0 * rows as f64);
        }
        let empty: Vec<Vec<f64>> = Vec::new();
        assert_eq!(auction(&empty).unwrap().vehicle_of_point, Vec::<usize>::new());
        assert!(matches!(auction(&[vec![1.0], vec![2.0]]), Err(AssignError::TooFewVehicles { .. })));
        assert!(matches!(auction(&[vec![1.0, f64::INFINITY]]), Err(AssignError::NonFiniteCost { .. })));
        for bad in [
            Schedule::fixed(0.0),
            Schedule { start: 0.5, factor: 4.0, end: 1.0 },
            Schedule { factor: 1.0, ..Schedule::fixed(1.0) },
        ] {
            let e = Problem::with_schedule(&[vec![1.0]], bad).unwrap_err();
            assert!(matches!(e, AssignError::Auction(RoundError::BadSchedule { .. })), "{e}");
        }
        let p = Problem::new(&[vec![1.0, 2.0]], EPS_M).unwrap();
        let e = finish(&p, &p.initial_state()).unwrap_err();
        assert!(matches!(e, AssignError::Auction(RoundError::Unfinished { rounds: 0 })), "{e}");
    }

    #[test]
    fn bid_is_best_minus_second_plus_eps() {
        let b = bid(7, &[10.0, 3.0, 4.0], &[0.0, 0.0, 0.5], 1.0).unwrap();
        // values -10, -3, -4.5: best object 1, second -4.5 -> 0 + 1.5 + 1
        assert_eq!(b, Bid { bidder: 7, object: 1, amount: 2.5 });
        // a tie goes to the first equal object from the bidder's own index on, at +eps
        assert_eq!(bid(0, &[2.0, 2.0], &[0.0, 0.0], 1.0).unwrap(), Bid { bidder: 0, object: 0, amount: 1.0 });
        assert_eq!(bid(3, &[2.0, 2.0], &[0.0, 0.0], 1.0).unwrap().object, 1);
        assert_eq!(bid(0, &[2.0], &[3.0], 0.5).unwrap().amount, 3.5);
        assert!(bid(0, &[], &[], 1.0).is_none());
        assert!(bid(0, &[1.0], &[0.0, 0.0], 1.0).is_none());
    }

    #[test]
    fn resolve_round_picks_the_highest_then_the_lower_id_and_rejects_bad_rounds() {
        let s = AuctionState {
            prices: vec![0.0; 2],
            owner: vec![None; 2],
            held: vec![None; 3],
            ..AuctionState::new(0, Schedule::fixed(1.0))
        };
        let bids = [
            Bid { bidder: 2, object: 0, amount: 2.0 },
            Bid { bidder: 1, object: 0, amount: 2.0 },
            Bid { bidder: 0, object: 1, amount: 1.0 },
        ];
        let n = resolve_round(&s, &bids).unwrap();
        assert_eq!(n.owner, vec![Some(1), Some(0)]);
        assert_eq!(n.held, vec![Some(1), Some(0), None]);
        assert_eq!((n.prices.clone(), n.round, n.bids), (vec![2.0, 1.0], 1, 3));
        // bidder 2 outbids 0 on object 1: 0 holds nothing again
        let m = resolve_round(&n, &[Bid { bidder: 2, object: 1, amount: 1.5 }]).unwrap();
        assert_eq!(m.held, vec![None, Some(0), Some(1)]);
        let e = |bids: &[Bid]| resolve_round(&n, bids).unwrap_err();
        assert!(matches!(e(&[Bid { bidder: 0, object: 1, amount: 9.0 }]), RoundError::UnexpectedBid { .. }));
        assert!(matches!(e(&[]), RoundError::MissingBid { bidder: 2, .. }));
        assert!(matches!(e(&[Bid { bidder: 2, object: 1, amount: 1.0 }]), RoundError::LowBid { .. }));
        assert!(matches!(e(&[Bid { bidder: 2, object: 5, amount: 9.0 }]), RoundError::BadObject { .. }));
        assert!(matches!(e(&[Bid { bidder: 2, object: 1, amount: f64::NAN }]), RoundError::LowBid { .. }));
        let dup = [Bid { bidder: 2, object: 1, amount: 3.0 }, Bid { bidder: 2, object: 0, amount: 3.0 }];
        assert!(matches!(e(&dup), RoundError::DuplicateBid { .. }));
        assert!(matches!(e(&[Bid { bidder: 9, object: 0, amount: 9.0 }]), RoundError::UnexpectedBid { .. }));
    }

    #[test]
    fn a_finished_phase_frees_every_bidder_and_keeps_the_prices() {
        let sched = Schedule { start: 8.0, factor: 4.0, end: 1.0 };
        let s = AuctionState::new(2, sched);
        let bids = [Bid { bidder: 0, object: 1, amount: 3.0 }, Bid { bidder: 1, object: 0, amount: 5.0 }];
        let n = resolve_round(&s, &bids).unwrap();
        assert_eq!((n.phase, n.eps, n.round), (1, 2.0, 1));
        assert_eq!(n.prices, vec![5.0, 3.0]);
        assert!(n.held.iter().all(Option::is_none) && n.owner.iter().all(Option::is_none));
        assert!(!n.is_done());
        let n =
            resolve_round(&n, &[Bid { bidder: 0, object: 1, amount: 4.0 }, Bid { bidder: 1, object: 0, amount: 6.0 }])
                .unwrap();
        assert_eq!((n.phase, n.eps), (2, 1.0));
        let n =
            resolve_round(&n, &[Bid { bidder: 0, object: 1, amount: 5.0 }, Bid { bidder: 1, object: 0, amount: 7.0 }])
                .unwrap();
        assert_eq!((n.phase, n.eps, n.held.clone()), (2, 1.0, vec![Some(1), Some(0)]));
        assert!(n.is_done());
    }

    fn paper(seed: u64, n_ugv: u32) -> Vec<Vec<f64>> {
        let src = include_str!("../../scenarios/paper.toml");
        let set = [format!("run.seed={seed}"), format!("ugv.count={n_ugv}")];
        let s = crate::scenario::parse(src, "paper.toml", "paper", &set).unwrap();
        let init = crate::init::initial_state(&s).unwrap();
        distance_matrix(&s.partition().unwrap().guard_points, &init.ugv_pos)
    }

    #[test]
    fn paper_layout_within_38_m_of_hungarian() {
        let (mut rounds, mut plain) = (Vec::new(), Vec::new());
        for seed in 1..=10u64 {
            let c = paper(seed, 38);
            let p = Problem::new(&c, EPS_M).unwrap();
            assert_eq!(p.bound(), 38.0);
            let (gap, o) = within_bound(&c, &p);
            let (_, u) = within_bound(&c, &Problem::with_schedule(&c, Schedule::fixed(EPS_M)).unwrap());
            println!(
                "paper seed {seed}: auction {:.3} m, hungarian +{gap:.3} m (bound 38 m), {} rounds in {} phases, \
                 {} bids, {} messages with the no-bids; unscaled: {} rounds, {} bids",
                o.assignment.total,
                o.rounds,
                o.phases,
                o.bids,
                u64::from(o.rounds) * 38,
                u.rounds,
                u.bids
            );
            rounds.push(o.rounds);
            plain.push(u.rounds);
        }
        let sum = |v: &[u32]| v.iter().map(|&r| u64::from(r)).sum::<u64>();
        assert!(sum(&rounds) < sum(&plain), "eps-scaling should save rounds: {rounds:?} vs {plain:?}");
        println!("paper seeds 1-10, rounds: scaled {rounds:?}, unscaled {plain:?}");
    }

    #[test]
    fn paper_layout_with_spares_within_bound() {
        for (seed, n_ugv) in [(1, 39), (2, 43), (3, 60), (4, 76)] {
            let c = paper(seed, n_ugv);
            let p = Problem::new(&c, EPS_M).unwrap();
            let (gap, o) = within_bound(&c, &p);
            println!(
                "paper seed {seed}, {n_ugv} UGVs: +{gap:.3} m (bound {} m), {} rounds, {} bids",
                o.bound, o.rounds, o.bids
            );
        }
    }
}
