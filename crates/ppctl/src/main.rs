//! ppctl command line.
fn main() {}
