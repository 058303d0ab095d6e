//! Certificates: "with confidence $1 - \beta$, a run drawn from this distribution leaves its
//! funnel with probability at most $\varepsilon$", from $N$ fresh samples run on the study
//! engine.
//!
//! | file | what |
//! |---|---|
//! | [`bound`] | $N$ from $\varepsilon$, $\beta$, $k$; the Clopper–Pearson interval |
//! | [`spec`] | the certify file, checked; the study of the $N$ samples |
//! | [`certificate`](mod@certificate) | the violations, the numerical check, the statement or its refusal |
//!
//! `docs/certify.md` documents the file and what `ppctl certify` writes.

pub mod bound;
pub mod certificate;
pub mod spec;

pub use certificate::{certificate, numerical_check, Certificate, NumericalCheck};
pub use spec::{Certification, Header};
