//! An opened FMU: its files, its model description and its loaded library.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use tempfile::TempDir;

use super::error::{HarnessError, Result};
use prrr_fmi_vocabulary::FmiVersion;

use super::backend::Backend;
use super::fmi2::Fmi2;
use super::fmi3::Fmi3;
use super::instance::{Capabilities, FmuInstance, Interface};
use super::logger::LogSink;
use super::model_description::{ModelDescription, ScalarVariable};
use super::session::{Api, Interfaces, Session};
use super::{archive, library};

/// How much an instance logs and where the messages go. Messages are always collected (see
/// [`FmuInstance::log`]); errors are logged by a well-behaved FMU whatever is chosen here.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Logging {
    /// `loggingOn = false`.
    #[default]
    Off,
    /// `loggingOn = true`, messages collected.
    On,
    /// `loggingOn = true`, messages collected and printed to stderr.
    Echo,
}

/// The parts of an FMU that its instances share and keep alive.
pub(crate) struct Shared {
    pub description: ModelDescription,
    pub directory: PathBuf,
    names: HashMap<String, usize>,
    /// The unpacked archive, deleted when the last user drops.
    _unpacked: Option<TempDir>,
}

impl Shared {
    pub fn variable(&self, name: &str) -> Result<&ScalarVariable> {
        self.names
            .get(name)
            .map(|&i| &self.description.variables[i])
            .ok_or_else(|| HarnessError::UnknownVariable(name.to_owned()))
    }
}

/// The loaded library, with the functions of its version.
#[derive(Clone)]
enum Loaded {
    Fmi2(Arc<Api<Fmi2>>),
    Fmi3(Arc<Api<Fmi3>>),
}

/// A loaded FMU (Co-Simulation, Model Exchange or both), ready to instantiate (any number of
/// times).
pub struct Fmu {
    shared: Arc<Shared>,
    library: Loaded,
}

impl std::fmt::Debug for Fmu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Fmu")
            .field("model", &self.shared.description.model_name)
            .field("directory", &self.shared.directory)
            .finish_non_exhaustive()
    }
}

impl Fmu {
    /// Unpacks an `.fmu` archive into a temporary directory and loads it.
    pub fn open(path: impl AsRef<Path>) -> Result<Self> {
        let unpacked = archive::unpack(path.as_ref())?;
        let directory = unpacked.path().to_path_buf();
        Self::load(directory, Some(unpacked))
    }

    /// Loads an FMU that is already unpacked in `directory`.
    pub fn from_directory(directory: impl AsRef<Path>) -> Result<Self> {
        let directory = directory.as_ref();
        let directory = directory
            .canonicalize()
            .map_err(|e| HarnessError::io(directory, e))?;
        Self::load(directory, None)
    }

    fn load(directory: PathBuf, unpacked: Option<TempDir>) -> Result<Self> {
        let description = ModelDescription::from_file(&directory.join("modelDescription.xml"))?;
        // One library: Co-Simulation's, else Model Exchange's (see `instantiate_as`).
        let identifier = match (&description.co_simulation, &description.model_exchange) {
            (Some(cs), _) => &cs.model_identifier,
            (None, Some(me)) => &me.model_identifier,
            (None, None) => return Err(HarnessError::NotCoSimulation),
        };
        let binary = directory
            .join(binary_path(description.fmi_version))
            .join(format!("{identifier}.so"));
        let library = library::open(&binary)?;
        let interfaces = Interfaces::of(&description);
        let library = match description.fmi_version {
            FmiVersion::Fmi2 => Loaded::Fmi2(Arc::new(Api::load(library, interfaces)?)),
            FmiVersion::Fmi3 => Loaded::Fmi3(Arc::new(Api::load(library, interfaces)?)),
        };
        let names = description
            .variables
            .iter()
            .enumerate()
            .map(|(i, v)| (v.name.clone(), i))
            .collect();
        Ok(Self {
            shared: Arc::new(Shared {
                description,
                directory,
                names,
                _unpacked: unpacked,
            }),
            library,
        })
    }

    pub fn model_description(&self) -> &ModelDescription {
        &self.shared.description
    }

    /// Where the FMU's files are (the temporary unpack directory for [`Fmu::open`]).
    pub fn directory(&self) -> &Path {
        &self.shared.directory
    }

    /// The variable with this name.
    pub fn variable(&self, name: &str) -> Result<&ScalarVariable> {
        self.shared.variable(name)
    }

    /// Creates a co-simulation instance. A NULL from the FMU becomes an error carrying what the
    /// FMU logged about it.
    pub fn instantiate(&self, name: &str, logging: Logging) -> Result<FmuInstance> {
        let capabilities = self
            .shared
            .description
            .co_simulation
            .as_ref()
            .ok_or(HarnessError::NotCoSimulation)?
            .into();
        self.instantiate_as(Interface::CoSimulation, capabilities, name, logging)
    }

    /// Creates a Model Exchange instance (as [`Fmu::instantiate`] does a Co-Simulation one).
    pub fn instantiate_model_exchange(&self, name: &str, logging: Logging) -> Result<FmuInstance> {
        let description = &self.shared.description;
        let me = description
            .model_exchange
            .as_ref()
            .ok_or(HarnessError::NotModelExchange)?;
        if let Some(cs) = &description.co_simulation {
            if cs.model_identifier != me.model_identifier {
                return Err(HarnessError::NotSupported {
                    function: "instantiate_model_exchange",
                    reason: "the ModelExchange and CoSimulation modelIdentifiers differ (the \
                             harness loads one library per FMU)",
                });
            }
        }
        self.instantiate_as(Interface::ModelExchange, me.into(), name, logging)
    }

    fn instantiate_as(
        &self,
        interface: Interface,
        capabilities: Capabilities,
        name: &str,
        logging: Logging,
    ) -> Result<FmuInstance> {
        let sink = LogSink::new(name, logging == Logging::Echo);
        let logging_on = logging != Logging::Off;
        let token = &self.shared.description.instantiation_token;
        let resources = self.shared.directory.join("resources");
        let backend: Box<dyn Backend> = match &self.library {
            Loaded::Fmi2(api) => Box::new(Session::new(
                api.clone(),
                interface,
                name,
                token,
                &resources,
                logging_on,
                sink,
            )?),
            Loaded::Fmi3(api) => Box::new(Session::new(
                api.clone(),
                interface,
                name,
                token,
                &resources,
                logging_on,
                sink,
            )?),
        };
        Ok(FmuInstance::new(
            name,
            backend,
            interface,
            capabilities,
            self.shared.clone(),
        ))
    }
}

/// The binaries folder of this platform, per FMI version.
pub fn binary_path(version: FmiVersion) -> &'static str {
    match version {
        FmiVersion::Fmi2 => "binaries/linux64",
        FmiVersion::Fmi3 => "binaries/x86_64-linux",
    }
}
