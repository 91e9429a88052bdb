//! Conversions between the core's tick data and the iceoryx2 wire types of
//! `cordon-bus`. Exact copies of every f64, so a multi-process run computes on the
//! very bits the in-process runner does.
//!
//! Bus agent ids are global: UGV i is `i`, UAV j is `n_ugv + j`.

use cordon_bus::wire::{FLAG_ACTIVE, FLAG_ALIVE};
use cordon_bus::{FrameHeader, FrameView, Globals as WireGlobals, VehicleState};
use cordon_core::frame::{Frame, Globals, Vehicle};
use cordon_core::switching::Phase;
use cordon_core::V2;

fn v2(a: [f64; 2]) -> V2 {
    V2::new(a[0], a[1])
}

/// The wire form of frame(t): header and every vehicle (UGVs first).
pub fn frame_to_wire(f: &Frame) -> (FrameHeader, Vec<VehicleState>) {
    let (phase, column) = f.phase.code();
    let header = FrameHeader {
        tick: f.tick,
        t: f.t,
        n_ugv: f.ugvs.len() as u32,
        n_uav: f.uavs.len() as u32,
        phase,
        column,
        stop: 0,
        _pad: 0,
    };
    let active = f.phase.uavs_active();
    let one = |v: &Vehicle, is_active: bool| VehicleState {
        pos: [v.pos.x, v.pos.y],
        vel: [v.vel.x, v.vel.y],
        flags: if v.alive { FLAG_ALIVE } else { 0 } | if is_active { FLAG_ACTIVE } else { 0 },
        _pad: 0,
    };
    let mut vs: Vec<VehicleState> = f.ugvs.iter().map(|v| one(v, true)).collect();
    vs.extend(f.uavs.iter().map(|v| one(v, active)));
    (header, vs)
}

/// frame(t) back from shared memory; an inconsistent frame is an error, not a panic.
pub fn frame_from_wire(v: &FrameView) -> Result<Frame, String> {
    let h = v.header();
    let (nu, na) = (h.n_ugv as usize, h.n_uav as usize);
    let vs = v.vehicles();
    if vs.len() != nu + na {
        return Err(format!("frame {}: {} vehicles, header says {} + {}", h.tick, vs.len(), nu, na));
    }
    let phase = Phase::from_code(h.phase, h.column)
        .ok_or_else(|| format!("frame {}: bad phase code {}/{}", h.tick, h.phase, h.column))?;
    let conv = |s: &VehicleState| Vehicle { pos: v2(s.pos), vel: v2(s.vel), alive: s.flags & FLAG_ALIVE != 0 };
    Ok(Frame {
        tick: h.tick,
        t: h.t,
        phase,
        ugvs: vs[..nu].iter().map(conv).collect(),
        uavs: vs[nu..].iter().map(conv).collect(),
    })
}

pub fn globals_to_wire(g: &Globals) -> WireGlobals {
    let (phase, column) = g.phase.code();
    WireGlobals {
        tick: g.tick,
        gamma: g.gamma,
        log_beta: g.log_beta,
        phi_g: g.phi_g,
        gamma_a: g.gamma_a,
        log_beta_a: g.log_beta_a,
        phase,
        column,
        goal_generation: g.goal_generation,
        _pad: 0,
    }
}

pub fn globals_from_wire(g: &WireGlobals) -> Result<Globals, String> {
    let phase = Phase::from_code(g.phase, g.column)
        .ok_or_else(|| format!("globals {}: bad phase code {}/{}", g.tick, g.phase, g.column))?;
    Ok(Globals {
        tick: g.tick,
        gamma: g.gamma,
        log_beta: g.log_beta,
        phi_g: g.phi_g,
        gamma_a: g.gamma_a,
        log_beta_a: g.log_beta_a,
        phase,
        goal_generation: g.goal_generation,
    })
}

pub fn goals_from_wire(g: &cordon_bus::Goals) -> cordon_core::frame::Goals {
    cordon_core::frame::Goals { generation: g.generation, points: g.points.iter().copied().map(v2).collect() }
}
