//! Which values run $i$ gets: grid axes form a Cartesian product of cells, and in every cell
//! the same `runs` samples of the random axes are drawn (common random numbers: a comparison
//! across a grid axis, the controller say, is paired).
//!
//! Run $i$ is sample $j = i \bmod R$ of cell $c = \lfloor i / R \rfloor$ ($R$ = `runs`;
//! the last grid axis, in key order, varies fastest). Sample $j$'s uniforms, and its noise
//! seed, come from a ChaCha8 stream seeded by $(s, j)$ alone ($s$ the study's seed): the runs
//! are the same for any thread count, shard split or resume point, and more runs leave the
//! first ones unchanged. A Latin-hypercube design stratifies each random axis into $R$ equal
//! slices of probability, sample $j$ in slice $\pi_a(j)$ of a permutation drawn from
//! $(s, a)$; it fixes the design by $R$ (more runs redraw it).

use super::axis::{Axis, Distribution};
use rand::seq::SliceRandom;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// How the random axes are sampled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Sampling {
    /// Independent draws.
    #[default]
    Random,
    /// Latin hypercube over the `runs` samples.
    LatinHypercube,
}

/// The axes of a study, in key order, with the sampling of its random ones.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    /// `(key, axis)`, sorted by key.
    pub axes: Vec<(String, Axis)>,
    /// Samples per grid cell, $R$.
    pub runs: u64,
    /// The study's seed $s$.
    pub seed: u64,
    /// Random or Latin hypercube.
    pub sampling: Sampling,
    /// Per random axis (by position among the random ones), the Latin-hypercube permutation.
    strata: Vec<Vec<u64>>,
}

/// What run $i$ is.
#[derive(Debug, Clone, PartialEq)]
pub struct RunPoint {
    /// $i$.
    pub index: u64,
    /// The grid cell $c$.
    pub cell: u64,
    /// The sample $j$ within the cell.
    pub sample: u64,
    /// The value of every axis, in the design's key order.
    pub values: Vec<toml::Value>,
    /// The seed of the run's sensor noise, from $(s, j)$.
    pub noise_seed: u64,
}

impl Design {
    /// A design over `axes` (any order; kept sorted by key).
    pub fn new(mut axes: Vec<(String, Axis)>, runs: u64, seed: u64, sampling: Sampling) -> Self {
        axes.sort_by(|a, b| a.0.cmp(&b.0));
        let random = axes
            .iter()
            .filter(|(_, a)| matches!(a, Axis::Random(_)))
            .count();
        let strata = match sampling {
            Sampling::Random => Vec::new(),
            Sampling::LatinHypercube => (0..random)
                .map(|a| {
                    let mut perm: Vec<u64> = (0..runs).collect();
                    perm.shuffle(&mut stream(seed, STRATA_STREAM, a as u64));
                    perm
                })
                .collect(),
        };
        Self {
            axes,
            runs,
            seed,
            sampling,
            strata,
        }
    }

    /// The number of grid cells: the product of the grid axes' lengths.
    pub fn cells(&self) -> u64 {
        self.axes
            .iter()
            .map(|(_, a)| match a {
                Axis::Grid(v) => v.len() as u64,
                Axis::Random(_) => 1,
            })
            .product()
    }

    /// All runs: cells × samples.
    pub fn total(&self) -> u64 {
        self.cells() * self.runs
    }

    /// The grid values of cell `cell`, one per grid axis in key order.
    pub fn cell_values(&self, cell: u64) -> Vec<toml::Value> {
        let mut rest = cell;
        let mut values: Vec<toml::Value> = Vec::new();
        for (_, axis) in self.axes.iter().rev() {
            if let Axis::Grid(v) = axis {
                let n = v.len() as u64;
                values.push(v[(rest % n) as usize].clone());
                rest /= n;
            }
        }
        values.reverse();
        values
    }

    /// Run `index`: its cell, sample, values and noise seed.
    pub fn point(&self, index: u64) -> RunPoint {
        let (cell, sample) = (index / self.runs, index % self.runs);
        let mut grid = self.cell_values(cell).into_iter();
        let mut rng = stream(self.seed, SAMPLE_STREAM, sample);
        // Within TOML's integers (signed 64-bit), as `sampled.seed` is written.
        let noise_seed: u64 = rng.random::<u64>() >> 1;
        let mut random_axis = 0;
        let values = self
            .axes
            .iter()
            .map(|(_, axis)| match axis {
                Axis::Grid(_) => grid.next().expect("one value per grid axis"),
                Axis::Random(d) => {
                    let u = open_unit(&mut rng);
                    let u = match self.sampling {
                        Sampling::Random => u,
                        Sampling::LatinHypercube => {
                            (self.strata[random_axis][sample as usize] as f64 + u)
                                / self.runs as f64
                        }
                    };
                    random_axis += 1;
                    toml::Value::Float(draw(d, u))
                }
            })
            .collect();
        RunPoint {
            index,
            cell,
            sample,
            values,
            noise_seed,
        }
    }
}

fn draw(d: &Distribution, u: f64) -> f64 {
    d.quantile(u)
}

/// A uniform in the open interval (0, 1): 53 random bits, offset by half a step.
fn open_unit(rng: &mut ChaCha8Rng) -> f64 {
    ((rng.random::<u64>() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
}

const SAMPLE_STREAM: u64 = 1;
const STRATA_STREAM: u64 = 2;

/// The ChaCha8 stream of `(seed, kind, n)`: the seed mixed by SplitMix64, one stream per
/// sample (or per Latin-hypercube axis).
fn stream(seed: u64, kind: u64, n: u64) -> ChaCha8Rng {
    let mixed = splitmix64(splitmix64(seed ^ kind.rotate_left(32)) ^ n);
    ChaCha8Rng::seed_from_u64(mixed)
}

/// SplitMix64's finaliser: a bijection of `u64` that spreads nearby seeds apart.
fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn design(sampling: Sampling, runs: u64) -> Design {
        Design::new(
            vec![
                (
                    "controller.ts".into(),
                    Axis::Grid(vec![3.0.into(), 7.0.into(), 15.0.into()]),
                ),
                (
                    "parameters.a".into(),
                    Axis::Random(Distribution::Uniform(8.0, 12.0)),
                ),
                (
                    "controller.kind".into(),
                    Axis::Grid(vec!["proposed".into(), "qiu".into()]),
                ),
            ],
            runs,
            42,
            sampling,
        )
    }

    #[test]
    fn grid_cells_multiply_and_the_last_key_varies_fastest() {
        let d = design(Sampling::Random, 4);
        assert_eq!(d.axes[0].0, "controller.kind");
        assert_eq!((d.cells(), d.total()), (6, 24));
        let cells: Vec<_> = (0..6).map(|c| d.cell_values(c)).collect();
        assert_eq!(cells[0], vec!["proposed".into(), 3.0.into()]);
        assert_eq!(cells[1], vec!["proposed".into(), 7.0.into()]);
        assert_eq!(cells[3], vec!["qiu".into(), 3.0.into()]);
    }

    #[test]
    fn samples_are_paired_across_cells_and_depend_on_seed_and_sample_only() {
        let d = design(Sampling::Random, 4);
        let a = d.point(1); // cell 0, sample 1
        let b = d.point(4 * 5 + 1); // cell 5, sample 1
        assert_eq!((a.sample, b.sample), (1, 1));
        assert_eq!(a.values[2], b.values[2], "the same draw in every cell");
        assert_eq!(a.noise_seed, b.noise_seed);
        assert_ne!(d.point(2).values[2], a.values[2]);
        // More runs leave the first samples as they were.
        let more = design(Sampling::Random, 40);
        assert_eq!(more.point(1).values, a.values);
        // Another seed, other draws.
        let other = Design::new(d.axes.clone(), 4, 43, Sampling::Random);
        assert_ne!(other.point(1).values[2], a.values[2]);
        let v = a.values[2].as_float().unwrap();
        assert!((8.0..12.0).contains(&v));
    }

    #[test]
    fn latin_hypercube_puts_one_sample_in_each_stratum() {
        let runs = 50;
        let d = design(Sampling::LatinHypercube, runs);
        let mut strata: Vec<u64> = (0..runs)
            .map(|i| {
                let v = d.point(i).values[2].as_float().unwrap();
                ((v - 8.0) / 4.0 * runs as f64) as u64
            })
            .collect();
        strata.sort_unstable();
        assert_eq!(strata, (0..runs).collect::<Vec<_>>());
    }

    #[test]
    fn nearby_seeds_give_unrelated_streams() {
        let a: u64 = stream(0, SAMPLE_STREAM, 0).random();
        let b: u64 = stream(1, SAMPLE_STREAM, 0).random();
        let c: u64 = stream(0, SAMPLE_STREAM, 1).random();
        assert!(a != b && a != c && b != c);
    }
}
