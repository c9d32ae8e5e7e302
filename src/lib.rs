#![allow(clippy::needless_range_loop)]
pub mod analysis;
pub mod batch;
pub mod config;
pub mod experiment;
pub mod io;
pub mod paper;
pub mod replication;
pub mod report;
pub mod sim;
