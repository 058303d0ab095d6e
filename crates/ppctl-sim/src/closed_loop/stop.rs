//! A request to end a run early: a deadline, or a flag that another thread sets (a server
//! cutting a run over its time limit, or one that a newer request supersedes).

use crate::SimError;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// When a run is to end early. Checked at every recorded sample, so a run ends within one
/// record interval of the request; the default never asks.
#[derive(Debug, Clone, Default)]
pub struct Stop {
    /// End at the first recorded sample after this instant.
    pub deadline: Option<Instant>,
    /// End at the first recorded sample after this is set.
    pub cancel: Option<Arc<AtomicBool>>,
}

impl Stop {
    /// A stop that never asks.
    pub fn never() -> Self {
        Self::default()
    }

    /// [`SimError::Interrupted`] at simulated time `t` if the run is to end now.
    pub fn check(&self, t: f64) -> Result<(), SimError> {
        if self
            .cancel
            .as_ref()
            .is_some_and(|c| c.load(Ordering::Relaxed))
        {
            return Err(SimError::Interrupted {
                t,
                why: "cancelled",
            });
        }
        if self.deadline.is_some_and(|d| Instant::now() >= d) {
            return Err(SimError::Interrupted {
                t,
                why: "over its time limit",
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stop_asks_when_cancelled_or_past_its_deadline_and_never_otherwise() {
        assert!(Stop::never().check(1.0).is_ok());
        let flag = Arc::new(AtomicBool::new(false));
        let stop = Stop {
            deadline: None,
            cancel: Some(flag.clone()),
        };
        assert!(stop.check(1.0).is_ok());
        flag.store(true, Ordering::Relaxed);
        assert!(matches!(
            stop.check(2.0),
            Err(SimError::Interrupted { t, why: "cancelled" }) if t == 2.0
        ));
        let late = Stop {
            deadline: Some(Instant::now()),
            cancel: None,
        };
        assert!(matches!(
            late.check(3.0),
            Err(SimError::Interrupted {
                why: "over its time limit",
                ..
            })
        ));
    }
}
