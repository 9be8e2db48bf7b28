//! Integration tests: real components built from source, loaded into the real host.
//! One binary, one module per topic, one shared runtime (see `skillhost_tests`).

mod acts;
mod architecture;
mod bounds;
mod conformance;
mod control_flow;
mod docs;
mod holds;
mod hostile;
mod kanban;
mod loading;
mod pick_up;
mod planning;
mod registry;
mod replay;
mod sandbox;
mod sdk_helpers;
mod sim;
mod skills;
mod tasks;
mod teaching;
mod transactions;
mod unload;
mod verify;
mod wit_versions;
