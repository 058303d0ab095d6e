//! Line plots written as SVG and PNG (with an embedded font).
