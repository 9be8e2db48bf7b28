//! What a skill component imports, and what the operator lets it import.
//!
//! Capabilities are decided from the component's import list before anything is
//! instantiated: wit-bindgen drops interfaces a guest never calls, so the imports are
//! exactly the host interfaces the skill's code can reach.

use crate::bindings::{PACKAGE, PACKAGE_VERSION, compatible_version};
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;

/// A host interface a skill may import.
#[derive(strum::IntoStaticStr, strum::Display, strum::EnumString, strum::VariantArray)]
#[strum(serialize_all = "kebab-case")]
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Interface {
    /// `world-model`: read and record entities and relations.
    WorldModel,
    /// `arm`.
    Arm,
    /// `gripper`.
    Gripper,
    /// `base`.
    Base,
    /// `perception`.
    Perception,
    /// `robot`: profile facts.
    Robot,
    /// `log`.
    Log,
}

impl Interface {
    /// Every interface.
    pub const ALL: &'static [Interface] = <Interface as strum::VariantArray>::VARIANTS;

    /// The WIT interface name, e.g. `world-model`.
    pub fn name(self) -> &'static str {
        self.into()
    }

    /// Parses a WIT interface name.
    pub fn from_name(name: &str) -> Option<Interface> {
        name.parse().ok()
    }
}

/// Which host interfaces a skill may import. WASI interfaces that the Rust standard
/// library pulls in (stdio, clocks, random, environment, exit, empty filesystem) are
/// always allowed: the sandbox gives them nothing to reach.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ImportPolicy {
    allowed: BTreeSet<Interface>,
}

impl Default for ImportPolicy {
    /// Everything the host offers.
    fn default() -> Self {
        ImportPolicy::allow(Interface::ALL.iter().copied())
    }
}

impl ImportPolicy {
    /// Allows exactly these interfaces.
    pub fn allow(interfaces: impl IntoIterator<Item = Interface>) -> ImportPolicy {
        ImportPolicy {
            allowed: interfaces.into_iter().collect(),
        }
    }

    /// Whether `interface` is allowed.
    pub fn allows(&self, interface: Interface) -> bool {
        self.allowed.contains(&interface)
    }

    /// The allowed interfaces.
    pub fn allowed(&self) -> impl Iterator<Item = Interface> + '_ {
        self.allowed.iter().copied()
    }
}

/// One import of a component, classified.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "class", rename_all = "kebab-case")]
pub enum Import {
    /// One of ours (`skillhost:skill/<interface>@0.1.x`).
    Host {
        /// The interface.
        interface: Interface,
    },
    /// `skillhost:skill/types`: type definitions only, always allowed.
    Types,
    /// A WASI interface from the sandbox's always-allowed set.
    Wasi {
        /// The full name, e.g. `wasi:cli/stdout@0.2.6`.
        name: String,
    },
    /// Anything else: networking, HTTP, another version of our package, ...
    Other {
        /// The full name.
        name: String,
        /// Why the host cannot give it.
        reason: String,
    },
}

/// WASI interfaces a Rust `wasm32-wasip2` guest imports through `std`, all backed by an
/// empty context (no preopens, no environment, fixed clocks).
const WASI_BASELINE: &[&str] = &[
    "wasi:cli/environment",
    "wasi:cli/exit",
    "wasi:cli/stdin",
    "wasi:cli/stdout",
    "wasi:cli/stderr",
    "wasi:cli/terminal-input",
    "wasi:cli/terminal-output",
    "wasi:cli/terminal-stdin",
    "wasi:cli/terminal-stdout",
    "wasi:cli/terminal-stderr",
    "wasi:io/error",
    "wasi:io/poll",
    "wasi:io/streams",
    "wasi:clocks/monotonic-clock",
    "wasi:clocks/wall-clock",
    "wasi:filesystem/types",
    "wasi:filesystem/preopens",
    "wasi:random/random",
    "wasi:random/insecure",
    "wasi:random/insecure-seed",
];

/// Classifies an import name such as `skillhost:skill/arm@0.1.0`.
pub fn classify(name: &str) -> Import {
    let (path, version) = name.split_once('@').unwrap_or((name, ""));
    if let Some(iface) = path.strip_prefix(PACKAGE).and_then(|r| r.strip_prefix('/')) {
        if !compatible_version(version) {
            return Import::Other {
                name: name.into(),
                reason: format!(
                    "built against {PACKAGE}@{version}; this host implements {PACKAGE}@{PACKAGE_VERSION}; components built against 0.1.0 up to it run unchanged"
                ),
            };
        }
        if iface == "types" {
            return Import::Types;
        }
        return match Interface::from_name(iface) {
            Some(interface) => Import::Host { interface },
            None => Import::Other {
                name: name.into(),
                reason: format!("`{iface}` is not an interface of {PACKAGE}@{PACKAGE_VERSION}"),
            },
        };
    }
    if WASI_BASELINE.contains(&path) && version.starts_with("0.2.") {
        return Import::Wasi { name: name.into() };
    }
    let reason = if path.starts_with("wasi:sockets") || path.starts_with("wasi:http") {
        "skills may not use the network".to_string()
    } else {
        "the skill host does not provide it".to_string()
    };
    Import::Other {
        name: name.into(),
        reason,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classifies_names() {
        assert_eq!(
            classify("skillhost:skill/arm@0.1.0"),
            Import::Host {
                interface: Interface::Arm
            }
        );
        assert_eq!(classify("skillhost:skill/types@0.1.0"), Import::Types);
        assert!(matches!(
            classify("wasi:cli/stdout@0.2.6"),
            Import::Wasi { .. }
        ));
        // Earlier 0.1 versions load unchanged; later or other lines do not.
        assert_eq!(
            classify("skillhost:skill/perception@0.1.2"),
            Import::Host {
                interface: Interface::Perception
            }
        );
        for refused in ["0.2.0", "0.1.3", "0.0.9", "1.1.0", "0.1", "x"] {
            assert!(
                matches!(classify(&format!("skillhost:skill/arm@{refused}")), Import::Other { reason, .. } if reason.contains("built against")),
                "{refused}"
            );
        }
        assert!(
            matches!(classify("wasi:sockets/tcp@0.2.6"), Import::Other { reason, .. } if reason.contains("network"))
        );
        assert!(matches!(
            classify("wasi:cli/stdout@0.3.0"),
            Import::Other { .. }
        ));
    }
}
