//! Library side of the `cordon` command: scenario loading and the in-process runner.

pub mod inproc;
pub mod load;
