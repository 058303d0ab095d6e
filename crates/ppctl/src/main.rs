//! `ppctl`: reproduce the paper, run scenarios, plot.

mod figures;
mod plot;

fn main() {}
