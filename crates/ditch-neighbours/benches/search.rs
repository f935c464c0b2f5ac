//! Criterion benchmarks of the neighbour search (filled in next).

fn main() {}
