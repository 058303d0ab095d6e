//! Figures 1–2 and 4–9 of the paper from recorded trajectories.
