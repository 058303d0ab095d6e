//! The simulator's integration tests, one binary: the paper end to end, sampled-data runs, order
//! three, allocation counts and the expression fuzzer.
//!
//! One binary per crate, not one per file: each test binary links the crate and all it
//! depends on, so a crate links once. A file here is a module.

mod alloc;
mod fuzz_expr;
mod fuzz_support;
mod paper;
mod sampled;
mod third_order;
