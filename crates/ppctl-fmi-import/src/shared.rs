//! What an opened FMU and each of its instances share, behind one `Arc`: the model
//! description, the loaded binaries and the unzipped folder, removed when the last of them
//! goes.

use std::ffi::CString;
use std::sync::Arc;

use crate::description::ModelDescription;
use crate::ffi::Binary;

/// One interface's binary.
pub(crate) struct Loaded {
    pub(crate) binary: Arc<Binary>,
    /// The binary's path inside the FMU, for messages.
    pub(crate) name: String,
    pub(crate) once_per_process: bool,
}

/// The opened FMU, as [`Fmu`](crate::Fmu) and every instance hold it.
pub(crate) struct Inner {
    pub(crate) description: ModelDescription,
    pub(crate) model_exchange: Option<Loaded>,
    pub(crate) co_simulation: Option<Loaded>,
    pub(crate) guid: CString,
    /// FMI 2.0: the `file://` URI of the `resources` folder; FMI 3.0: its path, ending in a
    /// separator.
    pub(crate) resource_location: CString,
    pub(crate) logging: bool,
    // Last: the folder is removed after the binaries are unloaded.
    pub(crate) _dir: tempfile::TempDir,
}
