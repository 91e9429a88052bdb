//! cordon-record against real in-process runs of the paper scenario.

mod csv;
mod figures;
mod fixture;
mod mcap;
mod runbin;
