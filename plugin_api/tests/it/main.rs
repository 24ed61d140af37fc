//! The plugin API's integration tests, one binary: built-in strategies, the generated header,
//! loading plugin libraries, out of process and in process.

mod builtins;
mod header;
mod loading;
mod processes;
mod support;
