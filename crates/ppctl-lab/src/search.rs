//! The optimiser under tuning and falsification: CMA-ES with BIPOP restarts (the `cmaes` crate)
//! on the unit box $[0, 1]^d$, seeded, each generation's candidates evaluated in parallel on the
//! current rayon pool.
//!
//! **Why `cmaes`.** It is the maintained Rust CMA-ES with restart strategies (IPOP, BIPOP) and a
//! seed for every random draw; `argmin` has no CMA-ES, and an ask/tell loop of our own on it
//! would be the hand-written substitute the crate already is. Its interface is a closure it
//! calls, not ask/tell, so the order of evaluations is recovered as follows.
//!
//! **Order and resume.** The objective is a pure function of the candidate. [`minimise`] runs
//! the seeded optimiser once in parallel, caching each candidate's value by its bits, then
//! replays the same seeded optimiser sequentially, answering from the cache: the replay asks for
//! exactly the same candidates (the optimiser's choices depend only on the values), in a fixed
//! order. A cache filled beforehand (from a file of earlier evaluations) makes the first pass
//! evaluate only what is missing: an interrupted search resumes to the result of an
//! uninterrupted one.
//!
//! **Bounds.** A candidate outside the box is evaluated at its projection onto the box, and the
//! squared distance to the box is added to its key, so the search is drawn back inside; every
//! point evaluated lies in the box.
//!
//! **Budget.** Exactly `budget` evaluations are made and returned (fewer if the optimiser ends
//! first). The optimiser itself stops at the end of the generation in which it reaches the
//! budget; candidates past it are answered with the worst key and never run.

use cmaes::restart::{RestartOptions, RestartStrategy};
use cmaes::DVector;
use std::collections::HashMap;
use std::sync::Mutex;

/// One evaluation of the search, in the order the optimiser asked for it.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluated<T> {
    /// The candidate in the unit box.
    pub point: Vec<f64>,
    /// What the objective returned besides its key.
    pub value: T,
    /// The key the optimiser minimised (smaller is better).
    pub key: f64,
}

/// The bits of a point, to find it again.
fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

/// `x` projected onto the unit box, and its squared distance to it.
fn project(x: &DVector<f64>) -> (Vec<f64>, f64) {
    let inside: Vec<f64> = x.iter().map(|v| v.clamp(0.0, 1.0)).collect();
    let outside = x
        .iter()
        .zip(&inside)
        .map(|(v, p)| (v - p).powi(2))
        .sum::<f64>();
    (inside, outside)
}

/// Minimises `objective` over the unit box of dimension `dim` with about `budget` evaluations,
/// seeded by `seed`, from at least `starts` starting points; `objective(point)` returns its value and the key to minimise (finite;
/// a non-finite key is taken as the worst). `known` holds values evaluated before (by point),
/// which are not evaluated again. Returns every evaluation in the order asked.
///
/// # Panics
/// If `dim` is 0 (the caller checks that something is searched).
pub fn minimise<T, F>(
    dim: usize,
    budget: usize,
    seed: u64,
    starts: usize,
    known: Vec<(Vec<f64>, T, f64)>,
    objective: F,
) -> Vec<Evaluated<T>>
where
    T: Clone + Send,
    F: Fn(&[f64]) -> (T, f64) + Sync,
{
    assert!(dim > 0, "nothing to search");
    let cache: Mutex<HashMap<Vec<u64>, (T, f64)>> = Mutex::new(
        known
            .into_iter()
            .map(|(x, value, key)| (bits(&x), (value, key)))
            .collect(),
    );
    let lookup = |x: &[f64]| cache.lock().ok()?.get(&bits(x)).cloned();
    let finite = |key: f64| if key.is_finite() { key } else { f64::MAX };
    let full = || cache.lock().map_or(true, |c| c.len() >= budget);
    // First pass: in parallel, filling the cache with at most `budget` evaluations.
    let evaluate = |x: &DVector<f64>| -> f64 {
        let (inside, outside) = project(x);
        let key = match lookup(&inside) {
            Some((_, key)) => key,
            None if full() => f64::MAX,
            None => {
                let (value, key) = objective(&inside);
                if let Ok(mut c) = cache.lock() {
                    c.insert(bits(&inside), (value, key));
                }
                key
            }
        };
        finite(key) + outside
    };
    restarter(dim, budget, seed, starts).run_parallel(|| &evaluate);
    // Second pass: the same search, in order, from the cache.
    let order: Mutex<Vec<Evaluated<T>>> = Mutex::new(Vec::new());
    let replay = |x: &DVector<f64>| -> f64 {
        let Ok(mut o) = order.lock() else {
            return f64::MAX;
        };
        if o.len() >= budget {
            return f64::MAX;
        }
        let (inside, outside) = project(x);
        // A miss is a candidate the first pass reached only after its budget was spent (its
        // threads took the generation in another order): evaluated here.
        let (value, key) = lookup(&inside).unwrap_or_else(|| objective(&inside));
        o.push(Evaluated {
            point: inside,
            value,
            key,
        });
        finite(key) + outside
    };
    restarter(dim, budget, seed, starts).run(|| replay);
    order.into_inner().unwrap_or_default()
}

/// BIPOP restarts from uniform starting means in the box (the crate's defaults: a first step of
/// a fifth of the box, growing populations alternating with small local runs), each capped at
/// `budget / starts` evaluations when `starts > 1`.
fn restarter(dim: usize, budget: usize, seed: u64, starts: usize) -> cmaes::restart::Restarter {
    let options = RestartOptions::new(dim, 0.0..=1.0, RestartStrategy::BIPOP(Default::default()))
        .max_function_evals(budget)
        .seed(seed);
    let options = if starts > 1 {
        options.max_function_evals_per_run(budget.div_ceil(starts).max(1))
    } else {
        options
    };
    options
        .build()
        .expect("the options are valid for any dim > 0")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The best evaluation.
    fn best<T>(e: &[Evaluated<T>]) -> &Evaluated<T> {
        e.iter().min_by(|a, b| a.key.total_cmp(&b.key)).unwrap()
    }

    /// Sphere centred at 0.3 in every coordinate.
    fn sphere(x: &[f64]) -> ((), f64) {
        ((), x.iter().map(|v| (v - 0.3).powi(2)).sum())
    }

    /// Rosenbrock's valley, its minimum (1, 1) moved to (0.6, 0.6) of the box: u = 4x - 1.4.
    fn rosenbrock(x: &[f64]) -> ((), f64) {
        let u: Vec<f64> = x.iter().map(|v| 4.0 * v - 1.4).collect();
        let f = (0..u.len() - 1)
            .map(|i| 100.0 * (u[i + 1] - u[i] * u[i]).powi(2) + (1.0 - u[i]).powi(2))
            .sum();
        ((), f)
    }

    #[test]
    fn finds_the_minimum_of_standard_functions_inside_the_box() {
        let e = minimise(4, 2000, 1, 1, Vec::new(), sphere);
        let b = best(&e);
        assert!(b.key < 1e-8, "sphere: {} at {:?}", b.key, b.point);
        assert!(
            b.point.iter().all(|v| (v - 0.3).abs() < 1e-3),
            "{:?}",
            b.point
        );
        let e = minimise(2, 3000, 2, 1, Vec::new(), rosenbrock);
        let b = best(&e);
        assert!(b.key < 1e-6, "rosenbrock: {} at {:?}", b.key, b.point);
        assert!(
            b.point.iter().all(|v| (v - 0.6).abs() < 1e-3),
            "{:?}",
            b.point
        );
        assert_eq!(e.len(), 3000, "the budget, exactly");
    }

    #[test]
    fn every_point_lies_in_the_box_even_when_the_minimum_is_outside() {
        // Minimum at x = 1.5 in every coordinate: the search presses on the face x = 1.
        let e = minimise(3, 600, 3, 1, Vec::new(), |x: &[f64]| {
            ((), x.iter().map(|v| (v - 1.5).powi(2)).sum())
        });
        assert!(e
            .iter()
            .all(|ev| ev.point.iter().all(|v| (0.0..=1.0).contains(v))));
        let b = best(&e);
        assert!(b.point.iter().all(|v| *v > 0.999), "{:?}", b.point);
    }

    #[test]
    fn a_seeded_search_repeats_and_does_not_depend_on_the_threads() {
        let run = |threads: usize, seed: u64| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| minimise(3, 300, seed, 1, Vec::new(), rosenbrock))
        };
        let one = run(1, 7);
        assert_eq!(
            one,
            run(2, 7),
            "two threads, the same evaluations in the same order"
        );
        assert_eq!(one, run(1, 7));
        assert_ne!(one, run(1, 8), "another seed, another search");
    }

    #[test]
    fn several_starts_search_several_basins() {
        // Two basins in 2-d, around (0.1, 0.1) and (0.9, 0.9), the second the deeper.
        let basins = |x: &[f64]| {
            let d = |c: f64| x.iter().map(|v| (v - c).powi(2)).sum::<f64>();
            ((), d(0.1).min(d(0.9) - 0.05))
        };
        let near = |e: &[Evaluated<()>], c: f64| {
            e.iter()
                .filter(|ev| ev.point.iter().all(|v| (v - c).abs() < 0.05))
                .count()
        };
        let e = minimise(2, 400, 1, 4, Vec::new(), basins);
        assert_eq!(e.len(), 400);
        assert!(
            near(&e, 0.1) > 0 && near(&e, 0.9) > 0,
            "{} near the first basin, {} near the second",
            near(&e, 0.1),
            near(&e, 0.9)
        );
        // The shallow basin's floor is 0: below it, the search found the deeper basin.
        assert!(best(&e).key < -0.04, "{}", best(&e).key);
    }

    #[test]
    fn known_values_are_not_evaluated_again_and_resume_to_the_same_search() {
        let whole = minimise(2, 200, 5, 1, Vec::new(), rosenbrock);
        // As if interrupted after 60 evaluations: those come from the file.
        let known: Vec<(Vec<f64>, (), f64)> = whole[..60]
            .iter()
            .map(|e| (e.point.clone(), (), e.key))
            .collect();
        let calls = std::sync::atomic::AtomicUsize::new(0);
        let resumed = minimise(2, 200, 5, 1, known, |x: &[f64]| {
            calls.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            rosenbrock(x)
        });
        assert_eq!(resumed, whole);
        let calls = calls.into_inner();
        assert!(
            calls <= whole.len() - 60,
            "{calls} evaluations for {} missing",
            whole.len() - 60
        );
    }
}
