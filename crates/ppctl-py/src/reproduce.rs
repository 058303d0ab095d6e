//! `ppctl reproduce`: the paper's Section 4.

use pyo3::prelude::*;

use crate::errors::command_error;

/// `ppctl reproduce`: the paper's Section 4 into `out`.
#[pyfunction]
pub(crate) fn reproduce(py: Python<'_>, out: std::path::PathBuf) -> PyResult<()> {
    py.detach(|| {
        let reproduced = ppctl::reproduce::reproduce(&out)?;
        reproduced
            .failure
            .map_or(Ok(()), |why| Err(anyhow::Error::msg(why)))
    })
    .map_err(|e| command_error(py, &e))
}
