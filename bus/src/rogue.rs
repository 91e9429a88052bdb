//! A rogue process for the fault tests (cargo feature `rogue`, enabled only by
//! `cordon-testkit`): a port that publishes raw wire samples on a run's services from
//! publishers nobody registered, malformed or not. Receivers must drop and count them.
//! Never part of a real run.

use iceoryx2::node::Node;
use iceoryx2::prelude::ipc;

use crate::domain::create_node;
use crate::error::BusError;
use crate::names::Role;
use crate::services::{
    self, ControlPublisher, FramePublisher, GlobalsPublisher, GoalsPublisher, LifecyclePublisher, MessagesPublisher,
};
use crate::spec::BusSpec;
use crate::wire::{Control, FrameHeader, Globals, GoalsHeader, Lifecycle, MessagesHeader, VehicleState};

/// Publishers on every lockstep topic of a run.
#[derive(Debug)]
pub struct RoguePort {
    frame: FramePublisher,
    globals: GlobalsPublisher,
    control: ControlPublisher,
    goals: GoalsPublisher,
    lifecycle: LifecyclePublisher,
    /// Only in a run with `comm.messages` (the service exists only there).
    messages: Option<MessagesPublisher>,
    _node: Node<ipc::Service>,
}

impl RoguePort {
    /// Opens the run's services (with the run's limits) and creates a publisher on each.
    pub fn new(spec: &BusSpec) -> Result<Self, BusError> {
        let node = create_node(&spec.run, Role::Observer)?;
        Ok(RoguePort {
            frame: services::frame_publisher(&node, spec)?,
            globals: services::globals_publisher(&node, spec)?,
            control: services::control_publisher(&node, spec, 0)?,
            goals: services::goals_publisher(&node, spec)?,
            lifecycle: services::lifecycle_publisher(&node, spec)?,
            messages: if spec.messages { Some(services::messages_publisher(&node, spec)?) } else { None },
            _node: node,
        })
    }

    /// A frame of any length (at most the run's vehicles) with any header.
    pub fn frame(&mut self, h: &FrameHeader, vs: &[VehicleState]) -> Result<(), BusError> {
        let mut s = self.frame.loan_slice_uninit(vs.len()).map_err(|e| BusError::iox("rogue loan frame", e))?;
        *s.user_header_mut() = *h;
        s.write_from_slice(vs).send().map(|_| ()).map_err(|e| BusError::iox("rogue send frame", e))
    }

    pub fn globals(&mut self, g: &Globals) -> Result<(), BusError> {
        self.globals.send_copy(*g).map(|_| ()).map_err(|e| BusError::iox("rogue send globals", e))
    }

    pub fn control(&mut self, c: &Control) -> Result<(), BusError> {
        self.control.send_copy(*c).map(|_| ()).map_err(|e| BusError::iox("rogue send control", e))
    }

    pub fn goals(&mut self, h: &GoalsHeader, pts: &[[f64; 2]]) -> Result<(), BusError> {
        let mut s = self.goals.loan_slice_uninit(pts.len()).map_err(|e| BusError::iox("rogue loan goals", e))?;
        *s.user_header_mut() = *h;
        s.write_from_slice(pts).send().map(|_| ()).map_err(|e| BusError::iox("rogue send goals", e))
    }

    pub fn lifecycle(&mut self, l: &Lifecycle) -> Result<(), BusError> {
        self.lifecycle.send_copy(*l).map(|_| ()).map_err(|e| BusError::iox("rogue send lifecycle", e))
    }

    /// A messages sample (a run with `comm.messages`): any header, any slice.
    pub fn messages(
        &mut self,
        h: &MessagesHeader,
        ms: &[[f64; cordon_core::frame::MSG_WORDS]],
    ) -> Result<(), BusError> {
        let Some(p) = self.messages.as_mut() else {
            return Err(BusError::InvalidSize { what: "messages", detail: "the run relays no messages".into() });
        };
        let mut s = p.loan_slice_uninit(ms.len()).map_err(|e| BusError::iox("rogue loan messages", e))?;
        *s.user_header_mut() = *h;
        s.write_from_slice(ms).send().map(|_| ()).map_err(|e| BusError::iox("rogue send messages", e))
    }
}
