//! Simulation of ppctl closed loops.
