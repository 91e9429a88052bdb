//! Everything derived once from a scenario that every role needs: the partition, the
//! switching automaton, both groups' navigation parameters, the formation and the
//! target's constants. Each process builds the same `Model` from the same scenario.

use crate::agreement::GoRule;
use crate::collision::Shell;
use crate::flocking::{FlockParams, Formation};
use crate::navigation::{NavMode, NavParams};
use crate::partition::{Partition, PartitionError};
use crate::scenario::{Nav, Scenario};
use crate::switching::{mean, SweepPlan, Switching};
use crate::target::TargetParams;

/// Derived, immutable model of one scenario.
#[derive(Debug, Clone)]
pub struct Model {
    pub scenario: Scenario,
    pub partition: Partition,
    pub switching: Switching,
    pub ugv_nav: NavParams,
    pub uav: FlockParams,
    pub formation: Formation,
    pub target: TargetParams,
    pub nav_mode: NavMode,
    /// The agreed go's constants (`run.decentralised`), None otherwise.
    pub go_rule: Option<GoRule>,
}

impl Model {
    pub fn new(s: &Scenario) -> Result<Self, PartitionError> {
        let partition = s.partition()?;
        // The plan's input is the formation at the go; UAVs are inert until then, so
        // that is their start, which every process derives from the scenario alone: the
        // processes (and the decentralised UAVs) agree on the plan without a message.
        let (uav_start, _) = crate::init::uav_start(s).map_err(|e| PartitionError(e.to_string()))?;
        let (fw, run_up) = (s.uav.footprint_width, s.uav.entry_run_up);
        let plan = SweepPlan::nearest(&partition.columns, mean(uav_start.iter().copied()), fw, run_up);
        let switching = Switching::new(&partition, plan, s.uav.turn_margin, s.ugv.go_threshold, fw, run_up);
        let g = &s.ugv;
        let ugv_nav = NavParams {
            length_unit: g.length_unit,
            shell: Shell::new(g.sensing_zone, g.protected_radius, g.length_unit),
            k: g.k,
            gain: g.gain,
        };
        let a = &s.uav;
        let uav = FlockParams {
            nav: NavParams {
                length_unit: a.length_unit,
                shell: Shell::new(a.sensing_zone, a.protected_radius, a.length_unit),
                k: a.k,
                gain: a.gain,
            },
            cruise_speed: a.cruise_speed,
            lateral_gain: a.lateral_gain,
            lateral_lookahead: a.lateral_lookahead,
            early_lateral: a.early_lateral,
            entry_tolerance: a.entry_tolerance,
            entry_run_up: a.entry_run_up,
            entry_wait: a.entry_wait,
            max_accel: a.max_accel,
        };
        let formation = Formation::line(a.count as usize, a.formation_spacing);
        let target = TargetParams {
            motion: s.target.motion,
            speed: s.target.speed,
            turn_rate: s.target.turn_rate,
            area: partition.area,
            columns: partition.columns.clone(),
        };
        let nav_mode = match s.comm.nav {
            Nav::Central => NavMode::Central,
            Nav::Local => NavMode::Local,
        };
        let go_rule = if s.run.decentralised {
            let c = &s.comm;
            let points = &partition.guard_points;
            let rule = GoRule::new(
                points,
                c.range,
                c.delay_ticks,
                c.drop_prob,
                g.length_unit,
                g.go_threshold,
                g.count as usize,
            )
            .map_err(|e| PartitionError(format!("run.decentralised: {e}")))?;
            Some(rule)
        } else {
            None
        };
        Ok(Model { scenario: s.clone(), partition, switching, ugv_nav, uav, formation, target, nav_mode, go_rule })
    }

    /// Whether the agents exchange neighbour messages (`comm.messages`, or
    /// `run.decentralised`: the go is agreed through them).
    pub fn messages(&self) -> bool {
        self.scenario.comm.messages || self.scenario.run.decentralised
    }

    /// The fleet and its numbering (UGVs first).
    pub fn fleet(&self) -> crate::frame::Fleet {
        crate::frame::Fleet { n_ugv: self.n_ugv(), n_uav: self.n_uav() }
    }

    pub fn n_ugv(&self) -> usize {
        self.scenario.ugv.count as usize
    }

    pub fn n_uav(&self) -> usize {
        self.scenario.uav.count as usize
    }

    pub fn dt(&self) -> f64 {
        self.scenario.run.dt
    }
}
