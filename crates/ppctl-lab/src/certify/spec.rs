//! The certify file: a study's distribution, the statement to certify, and the fresh samples
//! that certify it.
//!
//! ```toml
//! study = "../studies/paper-robustness.toml"   # the distribution: its random axes
//! [certify]
//! epsilon = 0.01            # the violation probability to bound
//! beta = 1e-6               # 1 - confidence
//! failures = 0              # violations allowed (k); N grows with it
//! seed = 7                  # the samples' seed: not the study's, nor a listed tuning's
//! controller = "proposed"   # when the study has a controller axis
//! tuned = ["../tuning/paper-robust-cvar.toml"]   # tunings whose samples chose the gains
//! set = ["sampled.rate=200"]   # overrides of every run, as --set
//! ```

use super::bound::sample_count;
use crate::scenario::{Problem, ScenarioError};
use crate::study::axis::Axis;
use crate::study::spec::CONTROLLER_AXIS;
use crate::study::Study;
use crate::tune::{Mode, Tune};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// How many passes, those with the smallest margins, the numerical check reruns.
pub const CHECKED_PASSES: usize = 5;

/// How much finer the numerical check integrates: the step or the tolerances divided by it.
pub const CHECK_REFINEMENT: f64 = 10.0;

/// `[certify]` as written.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Section {
    /// $\varepsilon$, the violation probability to bound.
    pub epsilon: f64,
    /// $\beta$: the statement holds with confidence $1 - \beta$.
    pub beta: f64,
    /// $k$, the violations allowed.
    #[serde(default)]
    pub failures: i64,
    /// The seed of the samples.
    pub seed: u64,
    /// The study's controller to certify, when it has a `controller` axis.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub controller: Option<String>,
    /// Tune files over a study whose samples chose the gains: their seeds are refused.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub tuned: Vec<String>,
    /// `key=value` overrides of every run's scenario (or `study.…` of the study), as `--set`
    /// takes them, applied before the command line's.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub set: Vec<String>,
}

/// The certify file as written.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct File {
    study: String,
    certify: Section,
}

/// A certify file read and checked: the statement, $N$, and the study that draws the $N$
/// samples.
#[derive(Debug, Clone)]
pub struct Certification {
    /// The certify file, for messages.
    pub origin: String,
    /// The study file that gives the distribution.
    pub study_file: String,
    /// `[certify]`, overrides applied.
    pub section: Section,
    /// $k$.
    pub failures: u64,
    /// $N$, the smallest sample count that meets the rule for $\varepsilon$, $\beta$, $k$.
    pub samples: u64,
    /// The study of the $N$ fresh samples: the distribution's random axes, independent draws
    /// from `[certify] seed`, the certified controller only.
    pub study: Study,
    /// The seeds refused: the study's own and each listed tuning's samples', by what they are.
    pub refused_seeds: Vec<(String, u64)>,
}

/// What a certification is beside its study: what a shard's part folder keeps
/// (`certify.json`), so that the parts merge without the files they came from.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
pub struct Header {
    /// The certify file.
    pub origin: String,
    /// The study file.
    pub study_file: String,
    /// `[certify]`.
    pub section: Section,
    /// $k$.
    pub failures: u64,
    /// $N$.
    pub samples: u64,
    /// The seeds refused.
    pub refused_seeds: Vec<(String, u64)>,
}

impl Certification {
    /// Its [`Header`].
    pub fn header(&self) -> Header {
        Header {
            origin: self.origin.clone(),
            study_file: self.study_file.clone(),
            section: self.section.clone(),
            failures: self.failures,
            samples: self.samples,
            refused_seeds: self.refused_seeds.clone(),
        }
    }

    /// The certification of `header` over `study` (as a part's manifest carries it).
    pub fn from_header(header: Header, study: Study) -> Self {
        Self {
            origin: header.origin,
            study_file: header.study_file,
            section: header.section,
            failures: header.failures,
            samples: header.samples,
            study,
            refused_seeds: header.refused_seeds,
        }
    }

    /// Reads the certify file at `path`. `sets` override `[certify]` (`certify.KEY=V`), the
    /// study file (`study.KEY=V`) or every run's scenario (any other key).
    pub fn load(path: &Path, sets: &[String]) -> Result<Self, ScenarioError> {
        let (text, origin) = crate::scenario::read_text(path)?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Self::parse(&text, &origin, &dir, sets)
    }

    /// As [`load`](Self::load), from text; `dir` is where the study's path starts.
    pub fn parse(
        text: &str,
        origin: &str,
        dir: &Path,
        sets: &[String],
    ) -> Result<Self, ScenarioError> {
        let invalid = |problems: Vec<Problem>| ScenarioError::Invalid {
            file: origin.to_string(),
            problems,
        };
        let problem = |key: &str, value: String, message: String| Problem {
            key: key.into(),
            value,
            message,
        };
        let (file, others): (File, _) =
            crate::scenario::read_with_own_sets(text, origin, sets, "certify.")?;
        let c = &file.certify;
        let others: Vec<String> = c.set.iter().cloned().chain(others).collect();
        let mut problems = Vec::new();
        for (key, v) in [("certify.epsilon", c.epsilon), ("certify.beta", c.beta)] {
            if !(v > 0.0 && v < 1.0) {
                problems.push(problem(key, v.to_string(), "must lie in (0, 1)".into()));
            }
        }
        if c.failures < 0 {
            problems.push(problem(
                "certify.failures",
                c.failures.to_string(),
                "must be 0 or more".into(),
            ));
        }
        if !problems.is_empty() {
            return Err(invalid(problems));
        }
        let failures = c.failures as u64;
        let samples = sample_count(c.epsilon, c.beta, failures).ok_or_else(|| {
            invalid(vec![problem(
                "certify",
                format!(
                    "epsilon = {}, beta = {}, failures = {failures}",
                    c.epsilon, c.beta
                ),
                format!("needs more than {} samples", super::bound::MAX_SAMPLES),
            )])
        })?;

        let study_path: PathBuf = dir.join(&file.study);
        let distribution = Study::load(&study_path, &others)?;
        let design = &distribution.design;
        let grids: Vec<&str> = design
            .axes
            .iter()
            .filter(|(k, a)| matches!(a, Axis::Grid(_)) && k != CONTROLLER_AXIS)
            .map(|(k, _)| k.as_str())
            .collect();
        if !grids.is_empty() {
            problems.push(problem(
                "study",
                file.study.clone(),
                format!(
                    "varies {} over a grid: a certificate is of one distribution; fix the grid's value with --set, or make it a random axis",
                    grids.join(", ")
                ),
            ));
        }
        if !design
            .axes
            .iter()
            .any(|(_, a)| matches!(a, Axis::Random(_)))
        {
            problems.push(problem(
                "study",
                file.study.clone(),
                "has no random axis: there is no distribution to draw from".into(),
            ));
        }
        let controller_axis = design.axes.iter().find(|(k, _)| k == CONTROLLER_AXIS);
        let mut study_sets = others.clone();
        match (controller_axis, &c.controller) {
            (Some((_, Axis::Grid(names))), Some(name)) => {
                if names.iter().any(|v| v.as_str() == Some(name)) {
                    study_sets.push(format!("study.vary.{CONTROLLER_AXIS}={{ grid = [{:?}] }}", name));
                } else {
                    problems.push(problem(
                        "certify.controller",
                        format!("{name:?}"),
                        format!("is not on the study's controller axis: {}", list(names)),
                    ));
                }
            }
            (Some((_, Axis::Grid(names))), None) => problems.push(problem(
                "certify.controller",
                "(missing)".into(),
                format!("the study compares controllers; name the one to certify: {}", list(names)),
            )),
            (None, Some(name)) => problems.push(problem(
                "certify.controller",
                format!("{name:?}"),
                "the study has no controller axis: its scenario's controller is certified; remove the key".into(),
            )),
            _ => {}
        }
        let mut refused_seeds = vec![(
            format!("the study's own samples ({})", file.study),
            design.seed,
        )];
        for tuned in &c.tuned {
            match Tune::load(Mode::Tune, &dir.join(tuned), &[], None) {
                Ok(t) => match t.samples {
                    Some(s) => refused_seeds.push((
                        format!("the samples the tuning {tuned} chose its gains on"),
                        s.study.design.seed,
                    )),
                    None => problems.push(problem(
                        "certify.tuned",
                        format!("{tuned:?}"),
                        "tunes a scenario, not a study's samples: it drew none".into(),
                    )),
                },
                Err(e) => problems.push(problem(
                    "certify.tuned",
                    format!("{tuned:?}"),
                    format!("cannot be read: {e}"),
                )),
            }
        }
        for (what, seed) in &refused_seeds {
            if *seed == c.seed {
                problems.push(problem(
                    "certify.seed",
                    c.seed.to_string(),
                    format!("is the seed of {what}: samples that chose or tested the design never certify it; choose another"),
                ));
            }
        }
        if !problems.is_empty() {
            return Err(invalid(problems));
        }
        study_sets.extend([
            format!("study.seed={}", c.seed),
            format!("study.runs={samples}"),
            "study.sampling=\"random\"".into(),
        ]);
        let study = Study::load(&study_path, &study_sets)?;
        Ok(Self {
            origin: origin.to_string(),
            study_file: study_path.display().to_string(),
            section: file.certify,
            failures,
            samples,
            study,
            refused_seeds,
        })
    }
}

fn list(values: &[toml::Value]) -> String {
    values
        .iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The repository's `certify/` folder, where a certify file's `../studies/…` starts.
    fn dir() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../certify")
    }

    fn parse(certify: &str) -> Result<Certification, ScenarioError> {
        let text = format!("study = \"../studies/paper-robustness.toml\"\n[certify]\n{certify}\n");
        Certification::parse(&text, "test.toml", &dir(), &[])
    }

    fn problems(certify: &str) -> Vec<Problem> {
        match parse(certify) {
            Err(ScenarioError::Invalid { problems, .. }) => problems,
            other => panic!("{certify}: {other:?}"),
        }
    }

    #[test]
    fn the_samples_are_fresh_independent_draws_of_the_one_controller() {
        let c = parse("epsilon = 0.05\nbeta = 1e-3\nseed = 7\ncontroller = \"proposed\"").unwrap();
        assert_eq!(c.samples, 135);
        let design = &c.study.design;
        assert_eq!((design.seed, design.total()), (7, 135));
        assert_eq!(design.sampling, crate::study::Sampling::Random);
        // The study's own samples (seed 4, a Latin hypercube over 100), which a tuning over the
        // study draws from: none of them is a sample of the certificate.
        let study = Study::load(&dir().join("../studies/paper-robustness.toml"), &[]).unwrap();
        let random = |values: &[toml::Value]| -> Vec<toml::Value> {
            values.iter().filter(|v| v.is_float()).cloned().collect()
        };
        let theirs: Vec<Vec<toml::Value>> = (0..study.design.total())
            .map(|i| random(&study.design.point(i).values))
            .collect();
        let controller = design
            .axes
            .iter()
            .position(|(k, _)| k == CONTROLLER_AXIS)
            .unwrap();
        for j in 0..c.samples {
            let point = design.point(j);
            assert_eq!(point.values[controller].as_str(), Some("proposed"));
            let mine = random(&point.values);
            assert_eq!(mine.len(), 10);
            assert!(
                theirs
                    .iter()
                    .all(|t| t.iter().zip(&mine).all(|(a, b)| a != b)),
                "sample {j} shares a value with the study's samples"
            );
        }
    }

    #[test]
    fn a_seed_that_chose_or_tested_the_design_is_refused() {
        // The study's own seed, and the tuning's over its samples (also the study's, 4).
        let p = problems("epsilon = 0.05\nbeta = 1e-3\nseed = 4\ncontroller = \"proposed\"");
        assert_eq!(p.len(), 1, "{p:?}");
        assert_eq!(p[0].key, "certify.seed");
        assert!(p[0].message.contains("the study's own samples"), "{p:?}");
        let p = problems(
            "epsilon = 0.05\nbeta = 1e-3\nseed = 4\ncontroller = \"proposed\"\n\
             tuned = [\"../tuning/paper-robust-cvar.toml\"]",
        );
        assert_eq!(p.len(), 2, "{p:?}");
        assert!(
            p[1].message
                .contains("paper-robust-cvar.toml chose its gains"),
            "{p:?}"
        );
    }

    #[test]
    fn bad_statements_and_studies_are_refused_naming_the_key() {
        let cases = [
            (
                "epsilon = 0.0\nbeta = 1e-3\nseed = 7\ncontroller = \"proposed\"",
                "certify.epsilon",
                "must lie in (0, 1)",
            ),
            (
                "epsilon = 0.1\nbeta = 1.0\nseed = 7\ncontroller = \"proposed\"",
                "certify.beta",
                "must lie in (0, 1)",
            ),
            (
                "epsilon = 0.1\nbeta = 0.1\nfailures = -1\nseed = 7\ncontroller = \"proposed\"",
                "certify.failures",
                "0 or more",
            ),
            (
                "epsilon = 0.1\nbeta = 0.1\nseed = 7",
                "certify.controller",
                "name the one to certify",
            ),
            (
                "epsilon = 0.1\nbeta = 0.1\nseed = 7\ncontroller = \"lqr\"",
                "certify.controller",
                "is not on the study's controller axis",
            ),
        ];
        for (text, key, message) in cases {
            let p = problems(text);
            assert_eq!(p[0].key, key, "{text}: {p:?}");
            assert!(p[0].message.contains(message), "{text}: {p:?}");
        }
        let grid = Certification::parse(
            "study = \"../studies/paper-ts-gain.toml\"\n[certify]\nepsilon = 0.1\nbeta = 0.1\nseed = 9\n",
            "test.toml",
            &dir(),
            &[],
        );
        match grid {
            Err(ScenarioError::Invalid { problems, .. }) => {
                assert!(
                    problems.iter().any(|p| p.message.contains("over a grid")),
                    "{problems:?}"
                );
            }
            other => panic!("{other:?}"),
        }
    }
}
