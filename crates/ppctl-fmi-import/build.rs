//! Compiles the C shim that gives the FMU a variadic `fmi2CallbackLogger` (stable Rust cannot
//! define a C-variadic function), against the FMI 2.0 headers vendored under `include/`.

fn main() {
    println!("cargo:rerun-if-changed=src/ffi/logger.c");
    println!("cargo:rerun-if-changed=include");
    cc::Build::new()
        .file("src/ffi/logger.c")
        .include("include")
        .warnings(true)
        .extra_warnings(true)
        .compile("ppctl_fmi2_logger");
}
