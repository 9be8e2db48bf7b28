//! Shared test code.
pub mod kanban;
