//! iceoryx2 configuration and node creation for a run.
//!
//! Every process of a run uses [`bus_config`]: iceoryx2's built-in default config
//! (deliberately not `Config::global_config()`, which reads whatever
//! `iceoryx2.toml` the process finds and warns on stderr in every process when
//! there is none — all processes of a run must use identical settings) with
//! * `global.prefix = "cordon.RUN."` — an iceoryx2 *domain* per run: every file in
//!   `/dev/shm` and [`IOX_ROOT`] starts with it, `Node::list` and
//!   `Service::list` only see the run's own nodes and services, and
//!   [`crate::remove_run`] can find every leftover by name;
//! * the three automatic dead-node scans switched off
//!   (`global.node.cleanup_dead_nodes_on_creation`,
//!   `global.node.cleanup_dead_nodes_on_destruction`,
//!   `global.service.cleanup_dead_nodes_on_open`, all `true` by default in 0.10).
//!   With them on, every process scans every node of the domain when it creates
//!   its node, opens each service and drops its node: start-up and shut-down become
//!   quadratic in the number of processes. Dead nodes are cleaned in one place
//!   instead, [`crate::cleanup_dead_nodes`], called by the world or the launcher;
//! * `global.root-path` = [`IOX_ROOT`] on tmpfs instead of `/tmp/iceoryx2`: every
//!   process creates its node's files there (and the first one each service's
//!   static config). On this machine `/tmp` is ext4: creating a thousand processes'
//!   files there cost seconds of system time per run (ext4's inode allocator scans
//!   its recently deleted inodes, and iceoryx2 fsyncs), and tmpfs costs none of it.
//!   A process of another language joins a run only with the same root and prefix.

use iceoryx2::config::Config;
use iceoryx2::node::{Node, NodeBuilder};
use iceoryx2::prelude::{ipc, FileName, NodeName, Path, SemanticString, SignalHandlingMode};

use crate::error::BusError;
use crate::names::{node_name, Role, RunId};

/// Where every run keeps iceoryx2's files outside `/dev/shm` (node directories,
/// service static configs): tmpfs, see the module docs.
pub const IOX_ROOT: &str = "/dev/shm/cordon-iceoryx2/";

/// The iceoryx2 config of a run (see the module docs).
pub fn bus_config(run: &RunId) -> Result<Config, BusError> {
    let mut config = Config::default();
    let prefix = run.domain_prefix();
    config.global.prefix =
        FileName::new(prefix.as_bytes()).map_err(|e| BusError::iox(format!("domain prefix {prefix:?}"), e))?;
    config.global.node.cleanup_dead_nodes_on_creation = false;
    config.global.node.cleanup_dead_nodes_on_destruction = false;
    config.global.service.cleanup_dead_nodes_on_open = false;
    config.defaults.publish_subscribe.subscriber_expired_connection_buffer = crate::limits::EXPIRED_CONNECTION_BUFFER;
    let root = Path::new(IOX_ROOT.as_bytes()).map_err(|e| BusError::iox(format!("root path {IOX_ROOT:?}"), e))?;
    config.global.set_root_path(&root);
    Ok(config)
}

/// Creates the node of `role` in the run's domain, with iceoryx2's signal handling
/// disabled (the node never swallows SIGINT/SIGTERM on our behalf).
pub(crate) fn create_node(run: &RunId, role: Role) -> Result<Node<ipc::Service>, BusError> {
    create_node_with(run, role, bus_config(run)?)
}

/// As [`create_node`], with room for `publishers` publishers leaving a subscriber at
/// once with samples unread (`subscriber_expired_connection_buffer`; the run's default
/// is [`crate::limits::EXPIRED_CONNECTION_BUFFER`]). Past it, iceoryx2 discards them
/// and prints a page-long warning for each: the away gateway's control subscribers saw every
/// local agent's `exiting` go at the end of a run.
pub(crate) fn create_node_for_publishers(
    run: &RunId,
    role: Role,
    publishers: usize,
) -> Result<Node<ipc::Service>, BusError> {
    let mut config = bus_config(run)?;
    let c = &mut config.defaults.publish_subscribe.subscriber_expired_connection_buffer;
    *c = (*c).max(publishers);
    create_node_with(run, role, config)
}

fn create_node_with(run: &RunId, role: Role, config: Config) -> Result<Node<ipc::Service>, BusError> {
    let name = node_name(run, role);
    let node_name = NodeName::new(&name).map_err(|e| BusError::iox(format!("node name {name:?}"), e))?;
    NodeBuilder::new()
        .name(&node_name)
        .config(&config)
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<ipc::Service>()
        .map_err(|e| BusError::iox(format!("create node {name}"), e))
}
