//! cargo xtask: validation suite (filled in by the driver work).
#![allow(missing_docs, dead_code)]
mod report;
fn main() {}
