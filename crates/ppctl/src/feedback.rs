//! What a command tells its caller while it works, before it returns its result: warnings on
//! its input, what it is doing, and how far long work has come. The library never prints; a
//! front end decides what to show (the command line prints all of it on standard error,
//! Python passes [`Silent`]).

/// The receiver of a command's warnings, notes and progress. Every method does nothing by
/// default.
///
/// Long work comes in stages (a study's runs, a search's evaluations, one controller's tuning
/// in a comparison): [`start`](Feedback::start), then one [`advance`](Feedback::advance) a
/// unit finished, possibly from several threads at once, then [`finish`](Feedback::finish).
pub trait Feedback: Sync {
    /// A warning on the input (a sampling rate too slow for a filter, say) that does not stop
    /// the command.
    fn warning(&self, _text: &str) {}

    /// A line on what the command is doing or has just done, not part of its result:
    /// `study.toml: 35 runs (7 done, 28 to run)`, `pid: tuned in 40 evaluations: …`.
    fn note(&self, _text: &str) {}

    /// A stage of `len` units named `units` (`runs`, `evaluations`) starts, `done` of them
    /// finished before (by a resumed journal).
    fn start(&self, _units: &str, _len: u64, _done: u64) {}

    /// One more unit of the stage finished.
    fn advance(&self) {}

    /// The stage ended, completed or not.
    fn finish(&self) {}
}

/// Feedback that goes nowhere: what a caller passes that wants only the result.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Feedback for Silent {}
