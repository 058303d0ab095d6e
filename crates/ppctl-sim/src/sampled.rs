//! Sampled-data simulation: the controller at a fixed rate with zero-order hold.
