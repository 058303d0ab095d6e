//! The importer's integration tests, one binary: the test FMUs of `tests/fmus/` (FMI 2.0 and
//! 3.0) through the whole crate, and FMUs made by other tools.
//!
//! One binary per crate, not one per file: each test binary links the crate and all it
//! depends on, so a crate links once. A file here is a module.
//!
//! Linux only: the 2.0 FMU is built as `binaries/linux64/duffing.so` (64-bit), the 3.0 one as
//! `binaries/x86_64-linux/duffing3.so` (x86-64 alone).

#[cfg(all(target_os = "linux", target_pointer_width = "64"))]
mod both_versions;
#[cfg(all(target_os = "linux", target_pointer_width = "64"))]
mod common;
#[cfg(all(target_os = "linux", target_pointer_width = "64"))]
mod duffing;
#[cfg(all(target_os = "linux", target_arch = "x86_64"))]
mod duffing3;
#[cfg(all(target_os = "linux", target_pointer_width = "64"))]
mod made_elsewhere;
// Its FMU builders are for the crates above; these tests use the pieces they are made of.
#[cfg(all(target_os = "linux", target_pointer_width = "64"))]
#[allow(dead_code)]
#[path = "../fmus/make.rs"]
mod make;
