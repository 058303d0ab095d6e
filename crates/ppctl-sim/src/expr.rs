//! Expressions of t and the state, parsed once and evaluated fast.
