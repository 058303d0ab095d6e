//! # ppctl-lab: the workbench over the simulation engine
//!
//! What a user writes and reads around a run: scenario files and the table of their keys,
//! comparisons, studies. The engine (plants, integrators, the closed loop, sampled-data runs,
//! expressions, metrics) is `ppctl-sim`; the controllers are `ppctl-core`. The functions here
//! return data and never print; the front ends (the `ppctl` command line, the Python package)
//! print and write.
//!
//! | module | what |
//! |---|---|
//! | [`scenario`] | scenario files: TOML, `--set` overrides, the key table, validation, building the loop |
//! | [`report`] | a run measured: status, reason, metrics, the scenario resolved |
//! | [`controller_table`] | the `[controller]` table of each law that shares a scenario: compare's entries, a study's runs, a tuning's candidates |
//! | [`compare`] | one scenario run with several controllers, judged by the same funnel |
//! | [`study`] | a scenario over grids and random draws of its keys: design, runs, summaries |
//! | [`certify`] | a bound on the probability of leaving the funnel, with its confidence, from fresh samples |
//! | [`search`] | the optimiser of tuning and falsification: seeded CMA-ES with restarts on the unit box |
//! | [`tune`] | a scenario's keys chosen to minimise weighted metrics under constraints |
//! | [`table`] | a table of typed columns and its CSV text: a study's runs |

pub mod certify;
pub mod compare;
pub mod controller_table;
pub mod report;
pub mod scenario;
pub mod search;
pub mod study;
pub mod table;
pub mod tune;
