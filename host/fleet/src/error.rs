//! What can go wrong between a host or an operator and the fleet.

/// A fleet operation's error. Messages say what was being done, on which bucket,
/// host or skill.
#[derive(Debug, thiserror::Error)]
pub enum FleetError {
    /// No connection to the NATS server.
    #[error("cannot connect to the fleet at {url}: {message}")]
    Connect {
        /// The server's URL (without a password).
        url: String,
        /// What the client said.
        message: String,
    },
    /// The credentials file could not be read or is not a credentials file.
    #[error("--fleet-creds {path}: {message}")]
    Credentials {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// A JetStream operation failed.
    #[error("{what}: {message}")]
    JetStream {
        /// What was being done ("reading bucket skillhost_hosts", ...).
        what: String,
        /// What the server or client said.
        message: String,
    },
    /// The NATS server refused the operation for these credentials.
    #[error("{what}: not permitted for these credentials ({message})")]
    Forbidden {
        /// What was being done.
        what: String,
        /// What the server said.
        message: String,
    },
    /// A component could not be published (it does not validate as a skill).
    #[error("{0}")]
    Invalid(String),
    /// A skill version that is not in the fleet's catalog.
    #[error(
        "{skill} {version} is not published in the fleet (run `skillhost fleet publish FILE.wasm` first)"
    )]
    NotPublished {
        /// The skill.
        skill: String,
        /// The version.
        version: String,
    },
    /// A selector that does not parse.
    #[error("selector `{selector}`: {message}")]
    Selector {
        /// The selector as given.
        selector: String,
        /// What is wrong.
        message: String,
    },
    /// A rollout that cannot start or go on.
    #[error("{0}")]
    Rollout(String),
    /// A stored record that does not parse (written by another version?).
    #[error("{what}: not a record this version understands: {message}")]
    Record {
        /// Which record.
        what: String,
        /// The parse error.
        message: String,
    },
}

impl FleetError {
    /// A JetStream error while doing `what`; permission violations are told apart.
    pub fn js(what: impl Into<String>, e: impl std::fmt::Display) -> FleetError {
        let message = e.to_string();
        let what = what.into();
        if message.contains("ermission") || message.contains("uthorization") {
            FleetError::Forbidden { what, message }
        } else {
            FleetError::JetStream { what, message }
        }
    }

    /// A stored record that does not parse.
    pub fn record(what: impl Into<String>, e: impl std::fmt::Display) -> FleetError {
        FleetError::Record {
            what: what.into(),
            message: e.to_string(),
        }
    }
}
