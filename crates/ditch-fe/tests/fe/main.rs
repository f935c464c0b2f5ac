//! The integration tests of ditch-fe, one binary: verification against exact and
//! analytic answers, rigid bodies, and the same bits on any thread count.
//! Heavy variants are `#[ignore]`d; run them with `cargo test -p ditch-fe -- --ignored`.

mod rigid_bodies;
mod threads;
mod verification;
